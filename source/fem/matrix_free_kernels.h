// Internal to source/fem: the run-time-degree sum-factorisation kernels
// (degrees 1 to 6) of FEEvaluation for the SIMD type of simd_width.h, which
// the library has for width 1 only. Instantiated by matrix_free_kernels_2d.cc
// and _3d.cc, one dimension each (minutes of compilation apiece), so that
// they build in parallel.
#ifndef elastosph_fem_matrix_free_kernels_h
#define elastosph_fem_matrix_free_kernels_h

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

#  define ELASTOSPH_FEM_KERNELS(dim)                                           \
    namespace dealii::internal                                                 \
    {                                                                          \
      template struct FEEvaluationFactory<dim, elastosph::fem::SIMDArray>;     \
      template struct FEFaceEvaluationFactory<dim, elastosph::fem::SIMDArray>; \
      template struct FEEvaluationHangingNodesFactory<                         \
        dim,                                                                   \
        double,                                                                \
        elastosph::fem::SIMDArray>;                                            \
    }
#else
// Width 1: the library's own kernels serve.
#  define ELASTOSPH_FEM_KERNELS(dim)
#endif

#endif
