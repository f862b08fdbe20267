// Internal to source/fem: the two ways of applying the stiffness K u.
#ifndef elastosph_fem_elastic_operator_h
#define elastosph_fem_elastic_operator_h

#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/la_parallel_vector.h>

#include <cstddef>
#include <memory>
#include <string>

namespace elastosph::fem
{
  using VectorType = dealii::LinearAlgebra::distributed::Vector<double>;

  /**
   * dst = K src for isotropic linear elasticity, K_ij = int lambda div phi_i
   * div phi_j + 2 mu eps(phi_i) : eps(phi_j), integrated with the
   * Gauss-Lobatto rule of the nodes (spectral elements). No boundary terms.
   */
  class ElasticOperator
  {
  public:
    virtual ~ElasticOperator() = default;

    /// dst = K src; src may carry up-to-date ghost values (then kept).
    virtual void
    vmult(VectorType &dst, const VectorType &src) const = 0;

    /// A vector with the layout (owned and ghost DoFs) vmult expects.
    virtual void
    initialize_dof_vector(VectorType &vector) const = 0;

    /// "matrix-free" or "assembled".
    virtual std::string
    name() const = 0;

    /// Bytes of the operator's stored data (matrix, or MatrixFree's index
    /// and mapping data).
    virtual std::size_t
    memory_consumption() const = 0;
  };

  /// MatrixFree with FEEvaluation of run-time degree on the build's widest
  /// SIMD type (simd_width.h).
  template <int dim>
  std::unique_ptr<ElasticOperator>
  make_matrix_free_operator(
    const dealii::Mapping<dim>              &mapping,
    const dealii::DoFHandler<dim>           &dofs,
    const dealii::AffineConstraints<double> &constraints,
    double                                   lambda,
    double                                   mu);

  /// An assembled TrilinosWrappers::SparseMatrix.
  template <int dim>
  std::unique_ptr<ElasticOperator>
  make_assembled_operator(const dealii::Mapping<dim>              &mapping,
                          const dealii::DoFHandler<dim>           &dofs,
                          const dealii::AffineConstraints<double> &constraints,
                          double                                   lambda,
                          double                                   mu);
} // namespace elastosph::fem

#endif
