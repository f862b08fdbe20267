#include <elastosph/analytic/time_function.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace elastosph::analytic
{
  TimeFunction
  parse_time_function(const std::string &name)
  {
    std::string n;
    for (const char c : name)
      n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    // 'c6 bump' (the scene files' spelling), 'c6-bump', 'c6_bump'.
    std::replace(n.begin(), n.end(), '-', '_');
    std::replace(n.begin(), n.end(), ' ', '_');
    if (n == "triangle")
      return TimeFunction::triangle;
    if (n == "c6_bump" || n == "c6" || n == "c6bump")
      return TimeFunction::c6_bump;
    if (n == "ricker")
      return TimeFunction::ricker;
    throw std::invalid_argument("unknown time function '" + name +
                                "'; allowed: triangle, c6_bump, ricker");
  }

  std::string
  to_string(const TimeFunction function)
  {
    switch (function)
      {
        case TimeFunction::triangle:
          return "triangle";
        case TimeFunction::c6_bump:
          return "c6_bump";
        case TimeFunction::ricker:
          return "ricker";
      }
    return "unknown";
  }

  TimeHistory::TimeHistory(const TimeFunction function, const double duration)
    : kind(function)
    , T(duration)
  {
    if (!(duration > 0.0) || !std::isfinite(duration))
      throw std::invalid_argument("time function duration must be > 0");
  }

  double
  TimeHistory::derivative(const double t, const unsigned int n) const
  {
    if (n > 3)
      throw std::invalid_argument("TimeHistory: derivative order must be <= 3");
    if (t < 0.0)
      return 0.0;
    switch (kind)
      {
        case TimeFunction::triangle:
          {
            if (t > T)
              return 0.0;
            const bool rising = (t < 0.5 * T);
            if (n == 0)
              return rising ? 2.0 * t / T : 2.0 - 2.0 * t / T;
            if (n == 1)
              return rising ? 2.0 / T : -2.0 / T;
            return 0.0;
          }
        case TimeFunction::c6_bump:
          {
            if (t > T)
              return 0.0;
            // f = 16384 u^7 (1-u)^7; Leibniz rule on the two factors (the
            // expanded monomial form cancels catastrophically near u = 1).
            const double u = t / T, v = 1.0 - u;
            auto         dpow = [](double x, int m) { // d^m/dx^m x^7
              double c = 1.0;
              for (int i = 0; i < m; ++i)
                c *= (7 - i);
              double p = 1.0;
              for (int i = 0; i < 7 - m; ++i)
                p *= x;
              return c * p;
            };
            static const double binom3[4][4] = {{1, 0, 0, 0},
                                                {1, 1, 0, 0},
                                                {1, 2, 1, 0},
                                                {1, 3, 3, 1}};
            double              sum          = 0.0;
            for (unsigned int m = 0; m <= n; ++m)
              sum += binom3[n][m] * dpow(u, m) * dpow(v, n - m) *
                     (((n - m) % 2) ? -1.0 : 1.0);
            double scale = 16384.0;
            for (unsigned int m = 0; m < n; ++m)
              scale /= T;
            return scale * sum;
          }
        case TimeFunction::ricker:
          {
            const double fp = 2.0 / T;
            const double a  = M_PI * M_PI * fp * fp;
            const double s  = t - 0.5 * T;
            const double g  = std::exp(-a * s * s);
            const double s2 = s * s;
            switch (n)
              {
                case 0:
                  return (1.0 - 2.0 * a * s2) * g;
                case 1:
                  return g * (4.0 * a * a * s2 * s - 6.0 * a * s);
                case 2:
                  return g * (-8.0 * a * a * a * s2 * s2 + 24.0 * a * a * s2 -
                              6.0 * a);
                default:
                  return g * s *
                         (16.0 * a * a * a * a * s2 * s2 -
                          80.0 * a * a * a * s2 + 60.0 * a * a);
              }
          }
      }
    return 0.0;
  }

  std::vector<double>
  TimeHistory::kinks() const
  {
    switch (kind)
      {
        case TimeFunction::triangle:
          return {0.0, 0.5 * T, T};
        case TimeFunction::c6_bump:
          return {0.0, T};
        case TimeFunction::ricker:
          return {};
      }
    return {};
  }

  double
  TimeHistory::support_end() const
  {
    return kind == TimeFunction::ricker
             ? std::numeric_limits<double>::infinity()
             : T;
  }
  double
  TimeHistory::effective_support_end() const
  {
    return kind == TimeFunction::ricker ? 1.5 * T : T;
  }
} // namespace elastosph::analytic
