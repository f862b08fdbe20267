#ifndef elastosph_sph_summation_by_parts_operator_h
#define elastosph_sph_summation_by_parts_operator_h

#include <elastosph/base/material.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_operator.h>

#include <array>
#include <vector>

namespace elastosph
{
  template <int dim>
  class SPHDiscretization;
  template <int dim>
  class ParticleSet;

  /**
   * The project's default scheme (Scheme = summation by parts,
   * doc/theory.md section 4): the elastic energy
   *   E(u) = 1/2 sum_a H_a eps_a : C : eps_a,   (grad u)_a = sum_j (D_j u)_a,
   * with D_j the (2,4) summation-by-parts derivative (SBPDerivative) along
   * the lattice lines of axis j and H = H_x H_y (H_z) its norm, so that
   *   rho u_tt = L u = -H^{-1} D^T H C D u - gamma (c_p / h)^2 H^{-1} R^T H R u
   *              + nodal tractions.
   * Because H D_j = Q_j with Q_j + Q_j^T the face quadrature of the norm,
   * L is symmetric in the H inner product, negative semidefinite (no
   * growing mode by construction), and exact for every quadratic
   * displacement at every particle: (L u)_a = div sigma - (w_a / H_a)
   * sigma n_a, w_a the face weight that also carries the loads. R is the
   * residual of the 5-point quadratic fit along each axis (zero on
   * quadratics): the consistent hourglass control of the odd-even modes of
   * the wide D^T D stencil.
   *
   * Needs the box lattice (Geometry/Shape = box, Particle jitter = 0, at
   * least 8 spacings per side). Matrix-free: two passes along lattice lines
   * for the elastic part, two for the hourglass part; no neighbour lists.
   */
  template <int dim>
  class SummationByPartsOperator : public SPHOperator<dim>
  {
  public:
    SummationByPartsOperator(const SPHDiscretization<dim> &discretization,
                             const Material               &material,
                             double                        hourglass);

    /**
     * Cells per axis of the box lattice of @p particles (generator order, x
     * fastest); throws InputError naming the requirement when the particles
     * are not such a lattice or a side has fewer than 8 spacings.
     */
    static std::array<unsigned int, dim>
    lattice_shape(const ParticleSet<dim> &particles);

    void
    vmult(std::vector<double>       &dst,
          const std::vector<double> &src) const override;

    unsigned int
    n_particles() const override
    {
      return n;
    }
    /// The exact coupling pattern, built on first use (the time stepping
    /// does not need it; the filter, deconvolution and analysis do).
    const std::vector<unsigned int> &
    row_start() const override
    {
      build_pattern();
      return starts;
    }
    const std::vector<unsigned int> &
    col() const override
    {
      build_pattern();
      return cols;
    }
    std::size_t
    memory_consumption() const override;

  private:
    unsigned int                      n;
    std::array<unsigned int, dim>     cells, stride;
    std::vector<SBPDerivative>        derivative; ///< one per axis
    double                            lambda, mu;
    double                            penalty; ///< gamma (c_p / h)^2
    std::vector<double>               inverse_norm;
    mutable std::vector<unsigned int> starts, cols;
    /// dst = -H^{-1} sum_j (D_j^T P_.j + penalty R_j^T Q_.j), the fields
    /// component-major (P[(i dim + j) n + a]); Q may be nullptr.
    void
    apply_transposed(std::vector<double> &dst,
                     const double        *P,
                     const double        *Q) const;
    void
    build_pattern() const;
    /// Scratch, component-major: H sigma_ij, then (hourglass) H R_j u_i.
    mutable std::vector<double> scratch;
  };
} // namespace elastosph

#endif
