// The SIMD kernels of FEEvaluation in 3D (matrix_free_kernels.h).
#include "matrix_free_kernels.h"

ELASTOSPH_FEM_KERNELS(3)
