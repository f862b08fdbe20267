// The matrix-free stiffness operator (the step-48 way): sum factorisation
// with FEEvaluation of run-time degree, vectorised over cells with the
// widest SIMD type of the build (simd_width.h; the kernels for degrees up
// to 6 are compiled in matrix_free_kernels_*d.cc).
// clang-format off
#include "simd_width.h"
// clang-format on

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/matrix_free/fe_evaluation.h>
#include <deal.II/matrix_free/matrix_free.h>
// MatrixFree's members for the SIMD type, which the library only has for
// width 1.
#include <deal.II/matrix_free/dof_info.templates.h>
#include <deal.II/matrix_free/mapping_info.templates.h>
#include <deal.II/matrix_free/mapping_info_storage.templates.h>
#include <deal.II/matrix_free/matrix_free.templates.h>
#include <deal.II/matrix_free/shape_info.templates.h>

#include "elastic_operator.h"

#include <string>

namespace elastosph::fem
{
  namespace
  {
    template <int dim>
    class MatrixFreeElasticOperator : public ElasticOperator
    {
    public:
      MatrixFreeElasticOperator(
        const dealii::Mapping<dim>              &mapping,
        const dealii::DoFHandler<dim>           &dofs,
        const dealii::AffineConstraints<double> &constraints,
        const double                             lambda,
        const double                             mu)
        : lambda(lambda)
        , mu(mu)
      {
        typename dealii::MatrixFree<dim, double, SIMDArray>::AdditionalData
          data;
        data.tasks_parallel_scheme =
          dealii::MatrixFree<dim, double, SIMDArray>::AdditionalData::none;
        data.mapping_update_flags =
          dealii::update_gradients | dealii::update_JxW_values;
        const unsigned int degree = dofs.get_fe().degree;
        matrix_free.reinit(mapping,
                           dofs,
                           constraints,
                           dealii::QGaussLobatto<1>(degree + 1),
                           data);
      }

      void
      vmult(VectorType &dst, const VectorType &src) const override
      {
        matrix_free.cell_loop(&MatrixFreeElasticOperator::local_apply,
                              this,
                              dst,
                              src,
                              true);
      }

      void
      initialize_dof_vector(VectorType &vector) const override
      {
        matrix_free.initialize_dof_vector(vector);
      }

      std::string
      name() const override
      {
        return "matrix-free, " + std::to_string(SIMDArray::size()) +
               " cells per SIMD batch";
      }

      std::size_t
      memory_consumption() const override
      {
        return matrix_free.memory_consumption();
      }

    private:
      void
      local_apply(const dealii::MatrixFree<dim, double, SIMDArray> &data,
                  VectorType                                       &dst,
                  const VectorType                                 &src,
                  const std::pair<unsigned int, unsigned int>      &range) const
      {
        dealii::FEEvaluation<dim, -1, 0, dim, double, SIMDArray> phi(data);
        for (unsigned int cell = range.first; cell < range.second; ++cell)
          {
            phi.reinit(cell);
            phi.gather_evaluate(src, dealii::EvaluationFlags::gradients);
            for (unsigned int q = 0; q < phi.n_q_points; ++q)
              {
                auto       sigma = phi.get_symmetric_gradient(q);
                const auto div   = dealii::trace(sigma);
                sigma *= 2. * mu;
                for (unsigned int d = 0; d < dim; ++d)
                  sigma[d][d] += lambda * div;
                phi.submit_symmetric_gradient(sigma, q);
              }
            phi.integrate_scatter(dealii::EvaluationFlags::gradients, dst);
          }
      }

      const double                               lambda, mu;
      dealii::MatrixFree<dim, double, SIMDArray> matrix_free;
    };
  } // namespace

  template <int dim>
  std::unique_ptr<ElasticOperator>
  make_matrix_free_operator(
    const dealii::Mapping<dim>              &mapping,
    const dealii::DoFHandler<dim>           &dofs,
    const dealii::AffineConstraints<double> &constraints,
    const double                             lambda,
    const double                             mu)
  {
    return std::make_unique<MatrixFreeElasticOperator<dim>>(mapping,
                                                            dofs,
                                                            constraints,
                                                            lambda,
                                                            mu);
  }

  template std::unique_ptr<ElasticOperator>
  make_matrix_free_operator<2>(const dealii::Mapping<2> &,
                               const dealii::DoFHandler<2> &,
                               const dealii::AffineConstraints<double> &,
                               double,
                               double);
  template std::unique_ptr<ElasticOperator>
  make_matrix_free_operator<3>(const dealii::Mapping<3> &,
                               const dealii::DoFHandler<3> &,
                               const dealii::AffineConstraints<double> &,
                               double,
                               double);
} // namespace elastosph::fem
