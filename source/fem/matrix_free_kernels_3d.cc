// The run-time-degree sum-factorisation kernels (degrees 1 to 6) of
// FEEvaluation for the SIMD type of simd_width.h in 3D; the library has them
// for width 1 only. The heaviest translation unit of the project (minutes), one
// per dimension so that they build in parallel.
// clang-format off
#include "simd_width.h"
// clang-format on

#if DEAL_II_VECTORIZATION_WIDTH_IN_BITS > 0
#  include <deal.II/matrix_free/evaluation_template_factory.templates.h>
// deal.II 9.4 gives the face factory's file the cell factory's include
// guard.
#  undef dealii_matrix_free_evaluation_template_factory_templates_h
#  include <deal.II/matrix_free/evaluation_template_face_factory.templates.h>
#  include <deal.II/matrix_free/evaluation_template_factory_hanging_nodes.templates.h>

namespace dealii::internal
{
  template struct FEEvaluationFactory<3, elastosph::fem::SIMDArray>;
  template struct FEFaceEvaluationFactory<3, elastosph::fem::SIMDArray>;
  template struct FEEvaluationHangingNodesFactory<3,
                                                  double,
                                                  elastosph::fem::SIMDArray>;
} // namespace dealii::internal
#endif
