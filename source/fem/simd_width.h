// Internal to source/fem, and only for the matrix-free operator's
// translation units; include it before any other header.
//
// Debian's deal.II is configured with DEAL_II_VECTORIZATION_WIDTH_IN_BITS =
// 0, so dealii::VectorizedArray<double> holds one double and MatrixFree's
// sum-factorisation kernels run scalar. The width is a property of the
// headers, not of the compiled library: these translation units lift it to
// what they are compiled for (-march=native: AVX-512 on Zen 5) before
// vectorization.h is read, name every vectorised type with that width
// explicitly, and compile the library's
// run-time-degree kernels for it themselves (matrix_free_kernels_*d.cc),
// which the library only has for width 1. Measured: K u on one core 3.6-5.1x
// faster (doc/benchmarks.md, "FEM with SIMD"), receivers equal to the scalar
// build's to 2.5e-14 (doc/fem.md).
#ifndef elastosph_fem_simd_width_h
#define elastosph_fem_simd_width_h

#ifdef dealii_vectorization_h
#  error "simd_width.h must be included before any deal.II header"
#endif

#include <deal.II/base/config.h>

#undef DEAL_II_VECTORIZATION_WIDTH_IN_BITS
#undef DEAL_II_COMPILER_VECTORIZATION_LEVEL
#if defined(__AVX512F__)
#  define DEAL_II_VECTORIZATION_WIDTH_IN_BITS 512
#  define DEAL_II_COMPILER_VECTORIZATION_LEVEL 3
#elif defined(__AVX__)
#  define DEAL_II_VECTORIZATION_WIDTH_IN_BITS 256
#  define DEAL_II_COMPILER_VECTORIZATION_LEVEL 2
#elif defined(__SSE2__)
#  define DEAL_II_VECTORIZATION_WIDTH_IN_BITS 128
#  define DEAL_II_COMPILER_VECTORIZATION_LEVEL 1
#else
#  define DEAL_II_VECTORIZATION_WIDTH_IN_BITS 0
#  define DEAL_II_COMPILER_VECTORIZATION_LEVEL 0
#endif

#include <deal.II/base/vectorization.h>

namespace elastosph::fem
{
  /// The widest SIMD type of this translation unit's instruction set, named
  /// with its width: deal.II's config.h has already fixed the default
  /// width of VectorizedArray<double> (to 1, as everywhere else).
  constexpr unsigned int simd_width =
    DEAL_II_VECTORIZATION_WIDTH_IN_BITS / 64 +
    (DEAL_II_VECTORIZATION_WIDTH_IN_BITS == 0);
  using SIMDArray = dealii::VectorizedArray<double, simd_width>;
} // namespace elastosph::fem

#endif
