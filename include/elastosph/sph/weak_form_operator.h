#ifndef elastosph_sph_weak_form_operator_h
#define elastosph_sph_weak_form_operator_h

#include <elastosph/base/material.h>
#include <elastosph/sph/sph_operator.h>

#include <vector>

namespace elastosph
{
  template <int dim>
  class SPHDiscretization;

  /**
   * The classic weak-form SPH ("double kernel estimate") with the
   * Randles-Libersky / Bonet-Lok gradient correction (doc/theory.md,
   * section "The weak form"):
   *
   *   (grad u)_a = sum_b V_b (u_b - u_a) (x) B_a g_ab,
   *   B_a = (sum_b V_b (x_b - x_a) (x) g_ab)^{-1},   g_ab = grad W(x_a - x_b),
   *   sigma_a = lambda tr(eps_a) I + 2 mu eps_a,  eps_a = sym (grad u)_a,
   *   (L u)_c = sum_b V_b (sigma_c B_c + sigma_b B_b) g_cb,
   *
   * the last being minus the derivative of the discrete strain energy
   * 1/2 sum_a V_a eps_a : sigma_a divided by V_c, so L is symmetric in the
   * V-weighted inner product and negative semidefinite, with the natural
   * (traction-free) surface of SPH. B_a is symmetric for a radial kernel.
   *
   * Matrix-free in two passes over the neighbour lists per application
   * (P_a = sigma_a B_a per particle, then the divergence sum), from the
   * pair data V_b g_ab and B_a computed once: the honest cost of the
   * scheme. vmult() uses an internal scratch array, so one operator must
   * not be applied from two threads at once.
   */
  template <int dim>
  class WeakFormOperator : public SPHOperator<dim>
  {
  public:
    WeakFormOperator(const SPHDiscretization<dim> &discretization,
                     const Material               &material);

    void
    vmult(std::vector<double>       &dst,
          const std::vector<double> &src) const override;

    unsigned int
    n_particles() const override
    {
      return n;
    }
    const std::vector<unsigned int> &
    row_start() const override
    {
      return starts;
    }
    const std::vector<unsigned int> &
    col() const override
    {
      return cols;
    }
    unsigned int
    pattern_hops() const override
    {
      return 2;
    }
    /// L = -V^-1 K with K symmetric: symmetric in the volumes.
    bool
    volume_symmetric() const override
    {
      return true;
    }

    std::size_t
    memory_consumption() const override;

    /// Pass 1 alone: the corrected displacement gradient of every particle
    /// (dim x dim row-major per particle, (grad u)_ij = d u_i / d x_j).
    std::vector<double>
    gradient(const std::vector<double> &u) const;

    /// The correction matrix B_a (dim x dim row-major per particle).
    const std::vector<double> &
    correction() const
    {
      return B;
    }

  private:
    unsigned int              n;
    double                    lambda, mu;
    std::vector<unsigned int> starts, cols;
    /// V_b g_ab per pattern entry (dim values; zero for b = a).
    std::vector<double> q;
    std::vector<double> B;
    /// P_a = sigma_a B_a of the last application.
    mutable std::vector<double> P;
  };
} // namespace elastosph

#endif
