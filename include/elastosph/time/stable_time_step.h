#ifndef elastosph_time_stable_time_step_h
#define elastosph_time_stable_time_step_h

#include <functional>
#include <vector>

namespace elastosph
{
  using LinearOperatorFunction =
    std::function<void(std::vector<double> &, const std::vector<double> &)>;

  /// Power iterations of the step-size estimate of non-symmetric operators.
  constexpr unsigned int default_power_iterations = 200;

  /**
   * Largest eigenvalue magnitude of a linear operator A (size @p n) by
   * power iteration from a fixed pseudo-random start (deterministic). The
   * operator may be non-symmetric: the estimate is the growth ratio
   * |A x_k| / |x_k| of the last iterate. For a symmetric A that is a lower
   * bound of the spectral radius that converges from below; for a
   * non-normal one it may lie on either side (|A x| / |x| can exceed the
   * spectral radius). The schemes that use it (paper, consistent) take
   * Safety factor (0.9 by default) times 2 / sqrt(estimate), which is safe
   * while the estimate is at least 0.81 of the largest |eigenvalue|
   * (StableTimeStep.PowerIterationOn NonSymmetricSchemes measures it). Central
   * differences for u'' = -A u are stable for dt < 2 / sqrt(lambda_max) on a
   * real spectrum.
   */
  double
  largest_eigenvalue(const LinearOperatorFunction &apply,
                     unsigned int                  n,
                     unsigned int iterations = default_power_iterations);

  /// What largest_eigenvalue_symmetric() found.
  struct LanczosEstimate
  {
    /// ritz + residual: the bound to use.
    double value = 0;
    /// Largest Ritz value, a lower bound of lambda_max.
    double ritz = 0;
    /// Residual norm |A y - ritz y|_W of its Ritz vector y (|y|_W = 1):
    /// an eigenvalue lies within it of ritz.
    double       residual   = 0;
    unsigned int iterations = 0;
  };

  /**
   * Largest eigenvalue of an operator A that is self-adjoint in the
   * weighted inner product <x, y> = sum_i w_i x_i y_i (w_i > 0, size n =
   * weights.size()), e.g. -L / rho of a scheme whose L is symmetric in the
   * particle volumes. Lanczos from the same start as largest_eigenvalue(),
   * without reorthogonalisation (the largest Ritz value is not affected by
   * the loss of orthogonality). It stops once the residual is below
   * @p tolerance times the Ritz value, or after @p max_iterations, and
   * returns ritz + residual. Some eigenvalue lies within the residual of
   * the Ritz value; that it is the largest one is not guaranteed, but from
   * a generic start the largest Ritz value converges to lambda_max first,
   * so ritz + residual bounds it once the top of the spectrum is resolved
   * (measured against dense spectra in tests/unit/test_stable_time_step.cc).
   * Tens of operator applications instead of the power iteration's
   * hundreds.
   */
  LanczosEstimate
  largest_eigenvalue_symmetric(const LinearOperatorFunction &apply,
                               const std::vector<double>    &weights,
                               double                        tolerance = 1e-2,
                               unsigned int max_iterations             = 300);
} // namespace elastosph

#endif
