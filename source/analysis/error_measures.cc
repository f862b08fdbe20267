#include <elastosph/analysis/error_measures.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace elastosph::analysis
{
  namespace
  {
    /// Indices [first, last] of the samples inside the window.
    std::pair<std::size_t, std::size_t>
    window_indices(const std::vector<double> &t,
                   const std::vector<double> &r,
                   const std::vector<double> &c,
                   const double               t0,
                   const double               t1)
    {
      if (t.size() != r.size() || t.size() != c.size())
        throw std::invalid_argument("error measures: traces differ in length");
      std::size_t first = t.size(), last = 0;
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] >= t0 && t[i] <= t1)
          {
            first = std::min(first, i);
            last  = std::max(last, i);
          }
      if (first == t.size() || last <= first)
        throw std::invalid_argument(
          "error measures: fewer than two samples in [" + std::to_string(t0) +
          ", " + std::to_string(t1) + "]");
      for (std::size_t i = first; i < last; ++i)
        if (!(t[i + 1] > t[i]))
          throw std::invalid_argument("error measures: times must increase");
      return {first, last};
    }

    /// Trapezoidal integral of g(i) over the window samples.
    template <typename G>
    double
    trapezoid(const std::vector<double> &t, std::size_t a, std::size_t b, G g)
    {
      double s = 0.0;
      for (std::size_t i = a; i < b; ++i)
        s += 0.5 * (t[i + 1] - t[i]) * (g(i) + g(i + 1));
      return s;
    }
  } // namespace

  double
  relative_l2_error(const std::vector<double> &t,
                    const std::vector<double> &r,
                    const std::vector<double> &c,
                    const double               t0,
                    const double               t1)
  {
    const auto   w   = window_indices(t, r, c, t0, t1);
    const double num = trapezoid(t, w.first, w.second, [&](std::size_t i) {
      return (c[i] - r[i]) * (c[i] - r[i]);
    });
    const double den = trapezoid(t, w.first, w.second, [&](std::size_t i) {
      return r[i] * r[i];
    });
    // A zero reference has no relative error: infinite against a signal,
    // undefined (NaN) against another zero, not the perfect score 0.
    if (!(den > 0.0))
      return num > 0.0 ? std::numeric_limits<double>::infinity()
                       : std::numeric_limits<double>::quiet_NaN();
    return std::sqrt(num / den);
  }

  double
  relative_max_error(const std::vector<double> &t,
                     const std::vector<double> &r,
                     const std::vector<double> &c,
                     const double               t0,
                     const double               t1)
  {
    const auto w   = window_indices(t, r, c, t0, t1);
    double     num = 0.0, den = 0.0;
    for (std::size_t i = w.first; i <= w.second; ++i)
      {
        num = std::max(num, std::abs(c[i] - r[i]));
        den = std::max(den, std::abs(r[i]));
      }
    if (!(den > 0.0))
      return num > 0.0 ? std::numeric_limits<double>::infinity()
                       : std::numeric_limits<double>::quiet_NaN();
    return num / den;
  }

  double
  time_shift(const std::vector<double> &t,
             const std::vector<double> &r,
             const std::vector<double> &c,
             const double               t0,
             const double               t1)
  {
    const auto        w  = window_indices(t, r, c, t0, t1);
    const std::size_t n  = w.second - w.first + 1;
    const double      dt = (t[w.second] - t[w.first]) / (n - 1);
    for (std::size_t i = w.first; i < w.second; ++i)
      if (std::abs(t[i + 1] - t[i] - dt) > 1e-6 * dt)
        throw std::invalid_argument(
          "time_shift: needs uniformly sampled traces");
    // A trace that is zero over the window (no wave has arrived, or none
    // computed) has no shift: every lag would correlate equally.
    const auto zero = [&](const std::vector<double> &x) {
      return std::all_of(x.begin() + w.first,
                         x.begin() + w.second + 1,
                         [](const double v) { return v == 0; });
    };
    if (zero(r) || zero(c))
      return std::numeric_limits<double>::quiet_NaN();
    // C(k) = sum_i c[i + k] r[i] over window samples, for |k| < n.
    const long          N = static_cast<long>(n);
    std::vector<double> C(2 * N - 1, 0.0);
    for (long k = -(N - 1); k <= N - 1; ++k)
      {
        double s = 0.0;
        for (long i = std::max(0L, -k); i < std::min(N, N - k); ++i)
          s += c[w.first + i + k] * r[w.first + i];
        C[k + N - 1] = s;
      }
    const auto it    = std::max_element(C.begin(), C.end());
    const long j     = static_cast<long>(it - C.begin());
    double     delta = 0.0;
    if (j > 0 && j < 2 * N - 2)
      {
        const double cm = C[j - 1], c0 = C[j], cp = C[j + 1];
        const double den = cm - 2.0 * c0 + cp;
        if (den < 0.0)
          delta = 0.5 * (cm - cp) / den;
      }
    return (static_cast<double>(j - (N - 1)) + delta) * dt;
  }

  double
  correlation_coefficient(const std::vector<double> &t,
                          const std::vector<double> &r,
                          const std::vector<double> &c,
                          const double               t0,
                          const double               t1)
  {
    const auto   w  = window_indices(t, r, c, t0, t1);
    const double cr = trapezoid(t, w.first, w.second, [&](std::size_t i) {
      return c[i] * r[i];
    });
    const double cc = trapezoid(t, w.first, w.second, [&](std::size_t i) {
      return c[i] * c[i];
    });
    const double rr = trapezoid(t, w.first, w.second, [&](std::size_t i) {
      return r[i] * r[i];
    });
    if (!(cc > 0.0) || !(rr > 0.0))
      return 0.0;
    return cr / std::sqrt(cc * rr);
  }

  TraceComparison
  compare_traces(const std::vector<double> &t,
                 const std::vector<double> &r,
                 const std::vector<double> &c,
                 const double               t0,
                 const double               t1)
  {
    TraceComparison out;
    out.rel_l2      = relative_l2_error(t, r, c, t0, t1);
    out.rel_max     = relative_max_error(t, r, c, t0, t1);
    out.time_shift  = time_shift(t, r, c, t0, t1);
    out.correlation = correlation_coefficient(t, r, c, t0, t1);
    return out;
  }

  double
  first_reflection_time(const double               c_p,
                        const std::vector<double> &s,
                        const std::vector<double> &x,
                        const std::vector<double> &lo,
                        const std::vector<double> &hi,
                        const std::vector<bool>   &reflecting)
  {
    const std::size_t dim = s.size();
    if ((dim != 2 && dim != 3) || x.size() != dim || lo.size() != dim ||
        hi.size() != dim)
      throw std::invalid_argument(
        "first_reflection_time: need 2 or 3 coordinates");
    if (!(c_p > 0.0))
      throw std::invalid_argument("first_reflection_time: c_p must be > 0");
    std::vector<bool> refl = reflecting;
    if (refl.empty())
      {
        refl.assign(2 * dim, true);
        refl[2 * dim - 1] = false; // the top face is the free surface
      }
    if (refl.size() != 2 * dim)
      throw std::invalid_argument(
        "first_reflection_time: need 2 dim face flags");
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < 2 * dim; ++f)
      {
        if (!refl[f])
          continue;
        const std::size_t d     = f / 2;
        const double      plane = (f % 2 == 0) ? lo[d] : hi[d];
        double            dist2 = 0.0;
        for (std::size_t e = 0; e < dim; ++e)
          {
            const double xm = (e == d) ? 2.0 * plane - x[e] : x[e];
            dist2 += (s[e] - xm) * (s[e] - xm);
          }
        best = std::min(best, std::sqrt(dist2) / c_p);
      }
    return best;
  }

  std::string
  error_csv_header()
  {
    return "method,receiver,component,rel_l2,rel_max,time_shift,correlation,"
           "window_start,window_end";
  }

  namespace
  {
    std::string
    csv_field(const std::string &s)
    {
      if (s.find_first_of(",\"\n") == std::string::npos)
        return s;
      std::string q = "\"";
      for (const char ch : s)
        {
          if (ch == '"')
            q += '"';
          q += ch;
        }
      return q + "\"";
    }
  } // namespace

  void
  write_error_csv(std::ostream &out, const std::vector<ErrorRow> &rows)
  {
    std::ostringstream s;
    s << std::setprecision(17);
    s << error_csv_header() << '\n';
    for (const ErrorRow &r : rows)
      s << csv_field(r.method) << ',' << csv_field(r.receiver) << ','
        << csv_field(r.component) << ',' << r.rel_l2 << ',' << r.rel_max << ','
        << r.time_shift << ',' << r.correlation << ',' << r.window_start << ','
        << r.window_end << '\n';
    out << s.str();
  }
} // namespace elastosph::analysis
