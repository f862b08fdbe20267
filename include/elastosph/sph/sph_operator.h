#ifndef elastosph_sph_sph_operator_h
#define elastosph_sph_sph_operator_h

#include <elastosph/sph/block_sparse_matrix.h>

#include <cstddef>
#include <memory>
#include <vector>

namespace elastosph
{
  struct Material;
  template <int dim>
  class SPHDiscretization;

  /**
   * The SPH elasticity operator as the solver sees it: (L u)_a, a force per
   * volume (rho u_tt = L u + loads), on interleaved vectors u[b * dim + k]
   * over the real particles. Implemented by the very-weak forms (paper and
   * consistent: assembled block matrix), the classic weak form
   * (matrix-free, two neighbour passes) and the summation-by-parts lattice
   * operator (the default).
   */
  template <int dim>
  class SPHOperator
  {
  public:
    virtual ~SPHOperator() = default;

    /// dst = L src (dst must have the size of src).
    virtual void
    vmult(std::vector<double> &dst, const std::vector<double> &src) const = 0;

    virtual unsigned int
    n_particles() const = 0;

    /**
     * The neighbour pattern of each row (real particles, the row's own
     * particle included, sorted): row a holds col()[k] for k in
     * [row_start()[a], row_start()[a+1]). The filter, deconvolution and
     * receiver sharpening sum over it. For the very-weak form it is the
     * matrix pattern; the weak form couples further (neighbours of
     * neighbours, pattern_hops() = 2).
     */
    virtual const std::vector<unsigned int> &
    row_start() const = 0;
    virtual const std::vector<unsigned int> &
    col() const = 0;

    /// How many steps along the pattern the coupling L_ab reaches.
    virtual unsigned int
    pattern_hops() const
    {
      return 1;
    }

    /**
     * Consistent scheme: per pattern entry the moving-least-squares weight
     * that reproduces quadratics; empty for the other schemes.
     */
    virtual const std::vector<double> &
    reproducing_weights() const
    {
      return no_weights;
    }

    /**
     * Whether L is symmetric in the particle volumes (V_a L_ab = V_b L_ba^T,
     * with the discretisation's volume()): then -L is self-adjoint in the
     * volume inner product and its step bound comes from Lanczos. The weak
     * form and the summation-by-parts scheme are; the very-weak forms (paper,
     * consistent) are not.
     */
    virtual bool
    volume_symmetric() const
    {
      return false;
    }

    /// Memory of the operator's data in bytes.
    virtual std::size_t
    memory_consumption() const = 0;

    /// The stored block matrix, or nullptr for a matrix-free operator.
    virtual const BlockSparseMatrix<dim> *
    stored_matrix() const
    {
      return nullptr;
    }

    /// The stored block matrix; throws for a matrix-free operator (use
    /// assemble_operator() where the matrix is needed for analysis).
    const BlockSparseMatrix<dim> &
    block_matrix() const;

  private:
    static const std::vector<double> no_weights;
  };

  /// The operator of the discretisation's scheme (SPH/Scheme).
  template <int dim>
  std::unique_ptr<SPHOperator<dim>>
  create_sph_operator(const SPHDiscretization<dim> &discretization,
                      const Material               &material);

  /**
   * The operator as an explicit block matrix, for analysis and tests (never
   * for time stepping): the stored matrix when there is one, else its
   * columns from applications to sums of unit vectors whose columns share
   * no row (graph colouring of the pattern^hops), so that each block is read
   * off exactly. Costs (number of colours) x dim applications.
   */
  template <int dim>
  BlockSparseMatrix<dim>
  assemble_operator(const SPHOperator<dim> &op);

  /**
   * Largest eigenvalue of -L / rho, for the central-difference step bound:
   * Lanczos in the volume inner product when op.volume_symmetric() (an
   * upper bound, tens of applications), else 200 power iterations (from
   * below). @p volume: the discretisation's particle volumes.
   */
  struct StepEigenvalue
  {
    double       value        = 0;
    bool         lanczos      = false;
    unsigned int applications = 0; ///< operator applications it took
  };

  template <int dim>
  StepEigenvalue
  stable_step_eigenvalue(const SPHOperator<dim>    &op,
                         const std::vector<double> &volume,
                         double                     density);
} // namespace elastosph

#endif
