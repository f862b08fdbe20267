#ifndef elastosph_tests_convolution_h
#define elastosph_tests_convolution_h

// The reference of the analytic traces' tests: a trace as the convolution
// of a pulse with the step (Heaviside) response, by quadrature.
#include <elastosph/analytic/lamb_3d.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace elastosph_test
{
  // int_0^b g(s) G(t - s) ds by adaptive quadrature, split at @p breaks
  // (kinks of g, arrivals of G at t - s = d / c) so that every singularity
  // sits at an end of a piece, where the clustering substitution of
  // integrate_adaptive absorbs it. A point load's G ~ (t_R - tau)^(-1/2)
  // just before the Rayleigh arrival @p t_R (ignored if <= 0) and is static
  // after it: that piece uses tau = t - s = t_R - w^2, which makes the
  // integrand 2 w g G smooth in w, and 64-point Gauss-Legendre, whose
  // nodes keep t_R - tau >= 1e-7 (t_R - tau)_max; adaptive quadrature
  // would evaluate G within an ulp of t_R, where tau rounds to t_R and G
  // is static, losing 2 sqrt(ulp) of the singular part (2e-9 of 0.03
  // here).
  inline double
  convolve(const std::function<double(double)> &g,
           const std::function<double(double)> &G,
           const double                         t,
           const double                         b,
           std::vector<double>                  breaks,
           const double                         t_R = 0)
  {
    const double s_R = t - t_R;
    if (t_R > 0)
      breaks.push_back(s_R);
    breaks.erase(std::remove_if(breaks.begin(),
                                breaks.end(),
                                [&](double s) { return !(s > 0 && s < b); }),
                 breaks.end());
    breaks.push_back(0.0);
    breaks.push_back(b);
    std::sort(breaks.begin(), breaks.end());
    double sum = 0;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i)
      {
        if (t_R > 0 && breaks[i] == s_R)
          {
            const double W = std::sqrt(breaks[i + 1] - s_R);
            for (const auto &q :
                 elastosph::analytic::internal::gauss_legendre_01(64))
              {
                const double w = W * q[0];
                sum += q[1] * W * 2 * w * g(s_R + w * w) * G(t_R - w * w);
              }
            continue;
          }
        const auto integrand = [&](double s) { return g(s) * G(t - s); };
        sum += elastosph::analytic::internal::integrate_adaptive(integrand,
                                                                 breaks[i],
                                                                 breaks[i + 1],
                                                                 1e-14,
                                                                 1e-12);
      }
    return sum;
  }
} // namespace elastosph_test

#endif
