// The assembled stiffness operator: a Trilinos (Epetra) sparse matrix with
// the same Gauss-Lobatto quadrature as the matrix-free one, kept to measure
// which is faster (doc/fem.md).
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>

#include "elastic_operator.h"

namespace elastosph::fem
{
  namespace
  {
    template <int dim>
    class AssembledElasticOperator : public ElasticOperator
    {
    public:
      AssembledElasticOperator(
        const dealii::Mapping<dim>              &mapping,
        const dealii::DoFHandler<dim>           &dofs,
        const dealii::AffineConstraints<double> &constraints,
        const double                             lambda,
        const double                             mu)
      {
        using namespace dealii;
        const MPI_Comm comm = dofs.get_communicator();
        owned               = dofs.locally_owned_dofs();
        DoFTools::extract_locally_relevant_dofs(dofs, relevant);

        DynamicSparsityPattern dsp(relevant);
        DoFTools::make_sparsity_pattern(dofs, dsp, constraints, false);
        SparsityTools::distribute_sparsity_pattern(dsp, owned, comm, relevant);
        matrix.reinit(owned, owned, dsp, comm);

        const FiniteElement<dim>            &fe = dofs.get_fe();
        FEValues<dim>                        fe_values(mapping,
                                fe,
                                QGaussLobatto<dim>(fe.degree + 1),
                                update_gradients | update_JxW_values);
        const FEValuesExtractors::Vector     displacement(0);
        const unsigned int                   n = fe.n_dofs_per_cell();
        FullMatrix<double>                   cell_matrix(n, n);
        std::vector<types::global_dof_index> indices(n);
        std::vector<SymmetricTensor<2, dim>> eps(n);
        std::vector<double>                  div(n);
        for (const auto &cell : dofs.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fe_values.reinit(cell);
              cell_matrix = 0;
              for (const unsigned int q : fe_values.quadrature_point_indices())
                {
                  for (unsigned int i = 0; i < n; ++i)
                    {
                      eps[i] = fe_values[displacement].symmetric_gradient(i, q);
                      div[i] = fe_values[displacement].divergence(i, q);
                    }
                  const double JxW = fe_values.JxW(q);
                  for (unsigned int i = 0; i < n; ++i)
                    for (unsigned int j = 0; j < n; ++j)
                      cell_matrix(i, j) += (lambda * div[i] * div[j] +
                                            2. * mu * (eps[i] * eps[j])) *
                                           JxW;
                }
              cell->get_dof_indices(indices);
              constraints.distribute_local_to_global(cell_matrix,
                                                     indices,
                                                     matrix);
            }
        matrix.compress(VectorOperation::add);
        communicator = comm;
      }

      void
      vmult(VectorType &dst, const VectorType &src) const override
      {
        matrix.vmult(dst, src);
      }

      void
      initialize_dof_vector(VectorType &vector) const override
      {
        vector.reinit(owned, relevant, communicator);
      }

      std::string
      name() const override
      {
        return "assembled";
      }

      std::size_t
      memory_consumption() const override
      {
        return matrix.memory_consumption();
      }

    private:
      dealii::IndexSet                       owned, relevant;
      MPI_Comm                               communicator;
      dealii::TrilinosWrappers::SparseMatrix matrix;
    };
  } // namespace

  template <int dim>
  std::unique_ptr<ElasticOperator>
  make_assembled_operator(const dealii::Mapping<dim>              &mapping,
                          const dealii::DoFHandler<dim>           &dofs,
                          const dealii::AffineConstraints<double> &constraints,
                          const double                             lambda,
                          const double                             mu)
  {
    return std::make_unique<AssembledElasticOperator<dim>>(mapping,
                                                           dofs,
                                                           constraints,
                                                           lambda,
                                                           mu);
  }

  template std::unique_ptr<ElasticOperator>
  make_assembled_operator<2>(const dealii::Mapping<2> &,
                             const dealii::DoFHandler<2> &,
                             const dealii::AffineConstraints<double> &,
                             double,
                             double);
  template std::unique_ptr<ElasticOperator>
  make_assembled_operator<3>(const dealii::Mapping<3> &,
                             const dealii::DoFHandler<3> &,
                             const dealii::AffineConstraints<double> &,
                             double,
                             double);
} // namespace elastosph::fem
