// Lamb's problem in 2D plane strain (issue 4): closed forms against the
// Cagniard quadrature and against the 3D point-load solution integrated
// along a line; late-time (logarithmic) statics via receiver differences;
// arrivals; plane-wave limit; strip integral two ways.
#include <elastosph/analytic/lamb_2d.h>

#include "convolution_test_tools.h"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

using namespace elastosph::analytic;

using elastosph_test::convolve;

namespace
{
  Material
  material_with_nu(double nu)
  {
    Material m;
    m.rho    = 0.9;
    m.mu     = 1.4;
    m.lambda = 2 * nu * m.mu / (1 - 2 * nu);
    return m;
  }
} // namespace

TEST(Lamb2D, ClosedFormMatchesCagniardQuadrature)
{
  // Tolerance 1e-8 relative (measured 1e-13), any nu, across P, S, R.
  for (double nu : {0.0, 0.25, 0.2631, 0.33, 0.49})
    {
      const Material m = material_with_nu(nu);
      const Lamb2D   L(m, SurfaceLoad{});
      const double   k     = m.s_wave_speed() / m.p_wave_speed();
      const double   gamma = m.s_wave_speed() / L.rayleigh_speed();
      for (double tau : {k + 1e-3,
                         0.5 * (k + 1),
                         1.01,
                         gamma - 1e-3,
                         gamma + 1e-3,
                         2.0,
                         30.0})
        {
          const double b = L.heaviside_line_shape_quadrature(tau);
          EXPECT_NEAR(L.heaviside_line_shape(tau),
                      b,
                      1e-8 * std::max(1.0, std::abs(b)))
            << "nu=" << nu << " tau=" << tau;
        }
    }
}

TEST(Lamb2D, LineOfPointLoadsIsTheLineLoad)
{
  // u_2D(x, t) = int u_3D(sqrt(x^2 + y^2), t) dy: an independent check of
  // the 2D formula (and its normalisation) by the 3D one. Tolerance 1e-7
  // relative (measured 1e-12; 1e-8 at nu near the double root).
  for (double nu : {0.2, 0.3})
    {
      const Material m = material_with_nu(nu);
      const Lamb2D   L2(m, SurfaceLoad{});
      const Lamb3D   L3(m, SurfaceLoad{});
      const double   x = 1.1;
      for (double t : {0.8, 1.5, 4.0})
        {
          const double Y = std::sqrt(std::pow(m.p_wave_speed() * t, 2) - x * x);
          std::vector<double> b = {0.0, Y};
          for (double c : {L3.rayleigh_speed(), m.s_wave_speed()})
            if (c * t > x)
              b.push_back(std::sqrt(c * c * t * t - x * x));
          std::sort(b.begin(), b.end());
          double sum = 0;
          for (std::size_t i = 0; i + 1 < b.size(); ++i)
            sum += 2 * elastosph::analytic::internal::integrate_adaptive(
                         [&](double y) {
                           return L3.heaviside_point_z(std::hypot(x, y), t);
                         },
                         b[i],
                         b[i + 1],
                         1e-15,
                         1e-12);
          const double line = L2.heaviside_line_z(x, t);
          EXPECT_NEAR(sum, line, 1e-7 * std::abs(line))
            << "nu=" << nu << " t=" << t;
        }
    }
}

TEST(Lamb2D, LateTimeLogarithmicStatics)
{
  // The 2D static displacement is defined up to a constant only; the
  // difference between two receivers tends to the Flamant value
  //   u(x1) - u(x2) = -(1 - nu) P / (pi mu) ln(x2 / x1)
  // with O(t^-2) corrections. Tolerance 1e-6 relative at t = 1e5 x
  // (measured 1e-12). The growth rate d u / d ln t -> -(1 - nu) P/(pi mu).
  for (double nu : {0.0, 0.25, 0.45})
    {
      const Material m = material_with_nu(nu);
      const Lamb2D   L(m, SurfaceLoad{});
      const double   P = 3.0, x1 = 0.4, x2 = 2.5, t = 2.5e5;
      const double   expect = -(1 - nu) * P / (M_PI * m.mu) * std::log(x2 / x1);
      EXPECT_NEAR(L.heaviside_line_z(x1, t, P) - L.heaviside_line_z(x2, t, P),
                  expect,
                  1e-6 * std::abs(expect));
      const double rate =
        (L.heaviside_line_z(x1, 2 * t, P) - L.heaviside_line_z(x1, t, P)) /
        std::log(2.0);
      EXPECT_NEAR(rate, -(1 - nu) * P / (M_PI * m.mu), 1e-6);
    }
}

TEST(Lamb2D, ArrivalTimes)
{
  // Zero before P, continuous start at P; logarithmic singularity at the
  // Rayleigh arrival (u grows by ln(100) * slope between 1e-4 and 1e-6
  // away, the slope being the same on both sides to 1e-3).
  const Material m;
  const Lamb2D   L(m, SurfaceLoad{});
  const double   x = 1.5;
  EXPECT_EQ(L.heaviside_line_z(x, 0.9999 * L.p_arrival(x)), 0.0);
  EXPECT_NEAR(L.heaviside_line_z(x, 1.0000001 * L.p_arrival(x)), 0.0, 1e-5);
  EXPECT_NEAR(L.rayleigh_speed(), std::sqrt(2 - 2 / std::sqrt(3.0)), 1e-13);
  const double tr = L.rayleigh_arrival(x);
  const double a1 = L.heaviside_line_z(x, tr - 1e-4),
               a2 = L.heaviside_line_z(x, tr - 1e-6);
  const double b1 = L.heaviside_line_z(x, tr + 1e-4),
               b2 = L.heaviside_line_z(x, tr + 1e-6);
  const double sa = (a2 - a1) / std::log(100.0),
               sb = (b2 - b1) / std::log(100.0);
  EXPECT_GT(std::abs(sa), 0.05);
  EXPECT_NEAR(sa, sb, 1e-3 * std::abs(sa));
}

TEST(Lamb2D, StripPlaneWaveAndTwoWays)
{
  // Under the strip before the edge signals: u = -p t / (rho c_p)
  // (tolerance 1e-12, measured 1e-16). Closed-form strip integral vs
  // adaptive quadrature of the line response over the strip: 1e-9
  // (measured 1e-14), inside, on the edge and outside.
  const Material m = material_with_nu(0.3);
  SurfaceLoad    ld;
  ld.centre = {{0.3, 0.0}};
  const Lamb2D L(m, ld);
  EXPECT_NEAR(L.heaviside_strip(0.35, 0.1, 2.0).heaviside,
              -2.0 * 0.1 / (m.rho * m.p_wave_speed()),
              1e-12);
  for (double x : {0.3, 0.5, 0.8, 2.1})
    for (double t : {0.3, 1.2, 3.0})
      {
        const double b = L.heaviside_strip_quadrature(x, t);
        EXPECT_NEAR(L.heaviside_strip(x, t).heaviside,
                    b,
                    1e-9 * std::max(1e-3, std::abs(b)))
          << x << " " << t;
      }
}

TEST(Lamb2D, TracesAreConsistent)
{
  // v = du/dt for every time function on the strip (central difference,
  // 1e-5 relative at smooth times). The values themselves are checked in
  // TracesAreConvolutionsOfTheStepResponse.
  for (TimeFunction f :
       {TimeFunction::triangle, TimeFunction::c6_bump, TimeFunction::ricker})
    {
      SurfaceLoad ld;
      ld.time_function = f;
      const Lamb2D L(Material{}, ld);
      const double h = 1e-5;
      for (double s : {0.9, 2.7})
        {
          const auto w = L.trace(1.4, {s - h, s, s + h});
          EXPECT_NEAR(w.velocity_z[1],
                      (w.displacement_z[2] - w.displacement_z[0]) / (2 * h),
                      1e-5 * std::max(0.1, std::abs(w.velocity_z[1])))
            << to_string(f) << " t=" << s;
        }
    }
}

TEST(Lamb2D, TracesAreConvolutionsOfTheStepResponse)
{
  // The load A f(t) H(t) is A [f(0) H(t) + int_0^t f'(s) H(t - s) ds] in
  // steps, so u(t) = A [f(0) G(t) + int_0^t f'(s) G(t - s) ds] with G the
  // Heaviside response (heaviside_strip, heaviside_line_z), and, moving the
  // derivative onto f, v(t) = A [f(0) G'(t) + f'(0) G(t) + int f''(s)
  // G(t - s) ds]. Both integrals by adaptive quadrature (1e-12 relative),
  // independent of the traces' closed-form ramps (triangle), tabulated
  // Hermite ramps (strip, smooth pulses) and 24-point Gauss ramp
  // convolutions (line, smooth pulses). T = 1.6 and A = 1.3 so that the
  // factors 2/T and A are seen. Tolerances, of the trace's peak over the
  // pulse and after (the peak asserted, so a zero trace fails): 1e-9 for the
  // triangle and 1e-8 for smooth pulses on the line (both sides exact up to
  // the quadratures; measured 1e-14 and 4e-10); 1e-5 for smooth pulses on
  // the strip (measured 2e-6, Ricker outside), whose cubic Hermite ramp on
  // cells h = T/200 errs by h^4/384 max|G'''| where G is smooth, but by
  // O(h^2) in the cells at the arrivals, where G' has logarithmic cusps:
  // O(h^3 max|f''|) after the convolution.
  const Material m = material_with_nu(0.3);
  for (const bool line : {false, true})
    for (TimeFunction fn :
         {TimeFunction::triangle, TimeFunction::c6_bump, TimeFunction::ricker})
      {
        SurfaceLoad ld;
        ld.centre        = {{0.3, 0.0}};
        ld.half_width    = line ? 0.0 : 0.5;
        ld.amplitude     = 1.3;
        ld.duration      = 1.6;
        ld.time_function = fn;
        const Lamb2D      L(m, ld);
        const TimeHistory f(fn, ld.duration);
        const double      A      = ld.amplitude;
        const bool        smooth = fn != TimeFunction::triangle;
        const double      tol    = !smooth ? 1e-9 : line ? 1e-8 : 1e-5;
        for (const double x : {0.4, 1.7})
          {
            if (line && x < 1)
              continue; // one line receiver suffices
            const std::string what = std::string(line ? "line " : "strip ") +
                                     to_string(fn) + " at " + std::to_string(x);
            std::vector<double> d = {std::abs(x - ld.centre[0])};
            if (!line)
              d = {std::abs(x - ld.centre[0] + ld.half_width),
                   std::abs(x - ld.centre[0] - ld.half_width)};
            auto G = [&](double s) {
              return line ? L.heaviside_line_z(d[0], s)
                          : L.heaviside_strip(x, s).heaviside;
            };
            auto dG = [&](double s) {
              return line ? L.impulse_line_z(d[0], s)
                          : L.heaviside_strip(x, s).rate;
            };
            std::vector<double> times; // the pulse and after, so the peak
            for (int k = 1; k <= 16; ++k)
              times.push_back(0.25 * k);
            const Trace tr     = L.trace(x, times);
            double      u_peak = 0, v_peak = 0, u_err = 0, v_err = 0;
            for (std::size_t i = 0; i < times.size(); ++i)
              {
                const double        t      = times[i];
                std::vector<double> breaks = f.kinks();
                for (double dd : d)
                  for (double c :
                       {m.p_wave_speed(), m.s_wave_speed(), L.rayleigh_speed()})
                    breaks.push_back(t - dd / c);
                const double b = std::min(t, f.support_end());
                const double u =
                  A * (f.value(0) * G(t) +
                       convolve([&](double s) { return f.first_derivative(s); },
                                G,
                                t,
                                b,
                                breaks));
                u_peak = std::max(u_peak, std::abs(u));
                u_err  = std::max(u_err, std::abs(tr.displacement_z[i] - u));
                if (!smooth)
                  continue; // v is G's differences: TracesAreConsistent
                const double v =
                  A *
                  (f.value(0) * dG(t) + f.first_derivative(0) * G(t) +
                   convolve([&](double s) { return f.second_derivative(s); },
                            G,
                            t,
                            b,
                            breaks));
                v_peak = std::max(v_peak, std::abs(v));
                v_err  = std::max(v_err, std::abs(tr.velocity_z[i] - v));
              }
            std::cout << "[measured] " << what << ": u peak " << u_peak
                      << ", error " << u_err / u_peak;
            if (smooth)
              std::cout << "; v peak " << v_peak << ", error "
                        << v_err / v_peak;
            std::cout << "\n";
            EXPECT_GT(u_peak, 0.01) << what;
            EXPECT_LT(u_err, tol * u_peak) << what;
            if (smooth)
              {
                EXPECT_GT(v_peak, 0.01) << what;
                EXPECT_LT(v_err, tol * v_peak) << what;
              }
          }
      }
}
