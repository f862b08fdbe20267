#ifndef elastosph_boundary_damping_layer_h
#define elastosph_boundary_damping_layer_h

#include <deal.II/base/point.h>

#include <vector>

namespace elastosph
{
  struct Scene;
  template <int dim>
  class Domain;

  /**
   * A damping layer (sponge, Cerjan et al. 1985; here in the mass-
   * proportional Rayleigh form) in front of the transmitting faces of a
   * box: the momentum equation becomes
   *
   *   rho u_tt = div sigma + f - rho d(x) u_t,
   *   d(x) = d_max xi^p,  xi = max(0, 1 - r(x) / L),  d_max = a c_p / L,
   *
   * with r the distance to the nearest transmitting face, L the `Damping
   * layer width`, a the `Damping layer strength` and p the `Damping layer
   * power` (section `Boundary conditions`). The dashpots at the face take
   * what the layer has not absorbed; the grading keeps the layer's own
   * reflection small. The damping acts on the velocity only, so a static
   * deformation (a step load) is not changed by it.
   *
   * The solvers add rho d(x_a) to the diagonal of their implicit damping
   * rows: SPH per particle (sph/sph_solver.cc), FEM per node of the lumped
   * mass (fem/fem_solver.cc), so its power rho d |v|^2 counts as absorbed
   * energy like the dashpots'. Boxes only (Scene::parse_parameters rejects
   * a layer on a Gmsh mesh).
   */
  template <int dim>
  class DampingLayer
  {
  public:
    DampingLayer(const Scene &scene, const Domain<dim> &domain);

    /// Is there a layer (Damping layer width > 0)?
    bool
    active() const
    {
      return !faces.empty();
    }

    /// d(x) (1 / time), 0 outside the layer.
    double
    coefficient(const dealii::Point<dim> &x) const;

    /// d_max = a c_p / L (1 / time); 0 without a layer.
    double
    max_coefficient() const
    {
      return d_max;
    }

  private:
    /// A transmitting face of the box: the plane x[axis] = position.
    struct Face
    {
      unsigned int axis;
      double       position;
    };
    std::vector<Face> faces;
    double            width = 0;
    double            d_max = 0;
    double            power = 0;
  };
} // namespace elastosph

#endif
