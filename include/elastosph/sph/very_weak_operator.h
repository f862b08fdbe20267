#ifndef elastosph_sph_very_weak_operator_h
#define elastosph_sph_very_weak_operator_h

#include <elastosph/base/material.h>
#include <elastosph/sph/block_sparse_matrix.h>
#include <elastosph/sph/sph_operator.h>

#include <vector>

namespace elastosph
{
  template <int dim>
  class SPHDiscretization;

  /**
   * The very-weak-form elasticity operator (eq. 14-15, 21-22): for every
   * real particle a,
   *
   *   (L u)_a = alpha_a [ sum_b K(x_a - x_b) V_b u_b
   *                      + sum_{b on the boundary} Gamma(x_a - x_b; n_b A_b)
   * u_b ]
   *
   * with K_ik = mu delta_ik W_,jj + (lambda + mu) W_,ik and
   * Gamma_ik = mu (s . grad W) delta_ik + mu s_i W_,k + lambda W_,i s_k,
   * s = n_b A_b the vector area of b (summed over b's faces, which is exact
   * since Gamma is linear in n dS). (L u)_a is a force per volume: rho u_tt
   * = L u + loads.
   *
   * The blocks are formed in two steps, per-pair kernel derivatives then
   * the material combination, so corrections of the kernel sums (moment
   * corrections of H and grad W per row) slot in between.
   */
  template <int dim>
  class VeryWeakOperator : public SPHOperator<dim>
  {
  public:
    VeryWeakOperator(const SPHDiscretization<dim> &discretization,
                     const Material               &material);

    /// dst = L src.
    void
    vmult(std::vector<double>       &dst,
          const std::vector<double> &src) const override
    {
      matrix.vmult(dst, src);
    }

    const BlockSparseMatrix<dim> *
    stored_matrix() const override
    {
      return &matrix;
    }

    unsigned int
    n_particles() const override
    {
      return matrix.n_rows();
    }
    const std::vector<unsigned int> &
    row_start() const override
    {
      return matrix.row_start;
    }
    const std::vector<unsigned int> &
    col() const override
    {
      return matrix.col;
    }
    std::size_t
    memory_consumption() const override
    {
      return matrix.memory_consumption();
    }

    /**
     * Consistent scheme: per block (a, b) the moving-least-squares weight
     * phi_ab with sum_b phi_ab p(x_b) = p(x_a) for every quadratic p; empty
     * for the paper's scheme.
     */
    const std::vector<double> &
    reproducing_weights() const override
    {
      return reproducing;
    }

  private:
    BlockSparseMatrix<dim> matrix;
    std::vector<double>    reproducing;
  };
} // namespace elastosph

#endif
