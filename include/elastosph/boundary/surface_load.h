#ifndef elastosph_boundary_surface_load_h
#define elastosph_boundary_surface_load_h

#include <elastosph/analytic/time_function.h>

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <functional>
#include <memory>
#include <vector>

namespace elastosph
{
  struct Scene;
  template <int dim>
  class SPHDiscretization;

  /**
   * Prescribed tractions on the SPH particles: the scene's `Surface load`
   * (the Lamb square, or a point force when Half width = 0) and the general
   * `Traction` expression. Both become a traction T_p(t) on each loaded
   * boundary patch p (particle b, face f), spread to the rows by eq. (16):
   *
   *   neighbour quadrature: F_a = alpha_a sum_p W_ab A_p T_p(t)
   *   particle  quadrature: F_a = alpha_a T_a(t) sum_p W_ab A_p   (eq. 19)
   *   nodal     quadrature: F_a = sum_{p of a} A_p T_p(t) / V_a
   *                         (the weak form's virtual work of the traction)
   *
   * F_a is a force per volume (rho u_tt = L u + F). The square's traction
   * on a patch is its average over the patch's rectangle (exact overlap of
   * the rectangle [x_b -+ s/2] clipped to the face with the square), so the
   * discrete total force sum_p A_p T_p is exact also when the square's
   * edges fall between particles (on a Gmsh mesh when its loaded face is a
   * uniform grid of the particles' spacing; elsewhere to the grid's
   * unevenness). Scheme = summation by parts instead
   * integrates the square against the tensor-product cardinal functions of
   * piecewise quintic interpolation on the face lattice, A_p T_p =
   * int_square T phi_p dA: the nodal loads (a few of them just outside the
   * square, some negative) then have the exact moments of the square load
   * up to degree 5 in each tangential coordinate, not only its total, and
   * the load error no longer dominates the scheme's. A point force F is shared
   * among the face's patches with weights W(x_p - x_0) A_p / sum W A, so its
   * total is exact too.
   */
  template <int dim>
  class SurfaceLoad
  {
  public:
    SurfaceLoad(const Scene &scene, const SPHDiscretization<dim> &disc);
    ~SurfaceLoad();

    /// Is any traction prescribed?
    bool
    active() const
    {
      return !rows.empty();
    }

    /// The particles whose force add_to() changes (ascending).
    std::vector<unsigned int>
    loaded_particles() const
    {
      std::vector<unsigned int> list;
      for (const auto &row : rows)
        list.push_back(row.a);
      return list;
    }

    /// F += force density of all tractions at time @p t (interleaved).
    void
    add_to(double t, std::vector<double> &force) const;

    /// sum_p A_p T_p(t): the total force the quadrature of eq. (16) sees.
    dealii::Tensor<1, dim>
    total_patch_force(double t) const;

    /// sum_a V_a F_a(t): the total force on the particles' momentum.
    dealii::Tensor<1, dim>
    total_particle_force(double t) const;

  private:
    struct Row
    {
      unsigned int a;
      // Entries (loaded patch index, alpha_a W_ab A_p).
      std::vector<std::pair<unsigned int, double>> weights;
    };

    const SPHDiscretization<dim> &disc;
    bool                          particle_quadrature;
    std::vector<Row>              rows;
    std::vector<unsigned int>     patch_particle; // b of each loaded patch
    std::vector<double>           patch_area;     // A_p
    // The Surface load part: T_p(t) = f(t) square_traction[p].
    std::vector<dealii::Tensor<1, dim>>    square_traction;
    std::unique_ptr<analytic::TimeHistory> history;
    // The Traction part: evaluated at the patch (or row) positions.
    std::vector<bool> expression_patch;
    std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &, double)>
      expression;
    // Row a's own loaded patch for the particle quadrature (-1: none).
    std::vector<int> own_patch;

    /// T_p(t) of every loaded patch.
    std::vector<dealii::Tensor<1, dim>>
    patch_tractions(double t) const;
  };
} // namespace elastosph

#endif
