// Lamb's problem in 3D (issue 4): closed forms against Pekeris, direct
// quadrature, Boussinesq/Love statics, arrival times, the plane-wave limit
// and two independent patch integrations. Each check states its tolerance
// and the value measured when it was written.
#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analytic/lamb_2d.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/io/receiver_series.h>

#include "convolution_test_tools.h"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace elastosph::analytic;

using elastosph_test::convolve;

namespace
{
  Material
  material_with_nu(double nu)
  {
    Material m;
    m.rho    = 1.3;
    m.mu     = 0.8;
    m.lambda = 2 * nu * m.mu / (1 - 2 * nu);
    return m;
  }

  SurfaceLoad
  paper_load(TimeFunction f = TimeFunction::triangle)
  {
    SurfaceLoad l; // square |x|,|y| <= 0.5 at the origin, amplitude 1, T = 2
    l.time_function = f;
    return l;
  }

  struct LambRun
  {
    int                                status;
    std::string                        output; ///< stdout and stderr
    std::vector<std::array<double, 3>> rows;   ///< t, uz, vz
  };

  // Run elastosph-lamb with @p args. It is built next to elastosph (both
  // at the build root) unless the build names it.
  LambRun
  run_lamb(const std::string &args)
  {
#ifdef ELASTOSPH_LAMB_BINARY
    const std::filesystem::path binary = ELASTOSPH_LAMB_BINARY;
#else
    const std::filesystem::path binary =
      std::filesystem::path(ELASTOSPH_BINARY).parent_path() / "elastosph-lamb";
#endif
    LambRun run{-1, "", {}};
    if (!std::filesystem::exists(binary))
      {
        run.output = "no " + binary.string() + " (build target elastosph-lamb)";
        return run;
      }
    FILE *pipe = popen((binary.string() + " " + args + " 2>&1").c_str(), "r");
    if (pipe == nullptr)
      {
        run.output = "popen failed";
        return run;
      }
    std::array<char, 4096> buffer;
    while (fgets(buffer.data(), buffer.size(), pipe))
      run.output += buffer.data();
    run.status = WEXITSTATUS(pclose(pipe));
    std::istringstream in(run.output);
    std::string        line;
    std::getline(in, line); // header
    while (std::getline(in, line))
      {
        std::array<double, 3> r;
        if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r[0], &r[1], &r[2]) == 3)
          run.rows.push_back(r);
      }
    return run;
  }
} // namespace

TEST(Lamb3D, RayleighSpeed)
{
  // nu = 1/4: c_R^2 = (2 - 2/sqrt3) c_s^2 exactly (c_R = 0.9194 c_s).
  Material m;
  EXPECT_NEAR(rayleigh_speed(m), std::sqrt(2 - 2 / std::sqrt(3.0)), 1e-13);
  EXPECT_NEAR(rayleigh_speed(m), 0.9194, 1e-4);
  // any nu: the root satisfies the Rayleigh equation
  // (2 - y)^2 = 4 sqrt(1 - k2 y) sqrt(1 - y), y = (c_R/c_s)^2; residual 1e-12.
  for (double nu : {0.0, 0.1, 0.3, 0.45, 0.499})
    {
      const Material mm = material_with_nu(nu);
      const double   y  = std::pow(rayleigh_speed(mm) / mm.s_wave_speed(), 2);
      const double   k2 = mm.mu / (mm.lambda + 2 * mm.mu);
      EXPECT_NEAR((2 - y) * (2 - y),
                  4 * std::sqrt(1 - k2 * y) * std::sqrt(1 - y),
                  1e-12)
        << nu;
    }
}

TEST(Lamb3D, GeneralNuMatchesPekerisClosedForm)
{
  // nu = 1/4: the general partial-fraction formula (numerical roots,
  // complex arithmetic) against Pekeris' closed form with exact algebraic
  // coefficients. Tolerance 1e-8 relative (measured 4e-15).
  const Lamb3D L(Material{}, paper_load());
  const double gamma = 1.0 / L.rayleigh_speed();
  double       worst = 0;
  for (double tau = 0.5; tau < 3.0; tau += 1.0 / 1237)
    {
      if (std::abs(tau - gamma) < 1e-6)
        continue;
      const double a = L.heaviside_point_shape(tau);
      const double b = Lamb3D::pekeris_shape(tau);
      worst = std::max(worst, std::abs(a - b) / std::max(1.0, std::abs(b)));
    }
  EXPECT_LT(worst, 1e-8);
}

TEST(Lamb3D, ClosedFormMatchesCagniardQuadratureAnyNu)
{
  // Closed form (real or complex spurious roots) against adaptive
  // quadrature of the Cagniard-de Hoop integral with the Rayleigh pole
  // subtracted. Tolerance 1e-8 (measured < 4e-15), nu from 0 to 0.49,
  // including the real-to-complex transition near nu = 0.2631.
  for (double nu : {0.0, 0.15, 0.2631, 0.3, 0.49})
    {
      const Lamb3D L(material_with_nu(nu), paper_load());
      const double k     = std::sqrt(0.8 / (material_with_nu(nu).lambda + 1.6));
      const double gamma = std::sqrt(0.8 / 1.3) / L.rayleigh_speed();
      for (double tau : {k + 1e-3,
                         0.5 * (k + 1),
                         0.999,
                         1.001,
                         0.5 * (1 + gamma),
                         gamma - 1e-3,
                         gamma + 1e-3,
                         2.0,
                         7.0})
        {
          const double a = L.heaviside_point_shape(tau);
          const double b = L.heaviside_point_shape_quadrature(tau);
          EXPECT_NEAR(a, b, 1e-8 * std::max(1.0, std::abs(b)))
            << "nu=" << nu << " tau=" << tau;
        }
    }
}

TEST(Lamb3D, LateTimeIsBoussinesq)
{
  // After the Rayleigh arrival the vertical surface displacement is the
  // static Boussinesq value -(1 - nu) P / (2 pi mu r) (downward).
  // Tolerance 1e-6 relative (measured 1e-15, also just after t_R).
  for (double nu : {0.0, 0.25, 0.35, 0.49})
    {
      const Lamb3D L(material_with_nu(nu), paper_load());
      const double r = 1.7, P = 2.5;
      const double u_static = -(1 - nu) * P / (2 * M_PI * 0.8 * r);
      EXPECT_NEAR(L.static_point_z(r, P), u_static, 1e-15);
      for (double t :
           {1.001 * L.rayleigh_arrival(r), 3 * L.rayleigh_arrival(r), 1e3})
        EXPECT_NEAR(L.heaviside_point_z(r, t, P),
                    u_static,
                    1e-6 * std::abs(u_static))
          << "nu=" << nu << " t=" << t;
      EXPECT_LT(u_static, 0.0); // z up: the surface moves down
    }
}

TEST(Lamb3D, PatchLateTimeIsLoveStatic)
{
  // The patch-integrated Heaviside response after the last Rayleigh
  // arrival equals the Boussinesq solution integrated over the square in
  // closed form (Love 1929). Tolerance 1e-6 relative (measured <= 3e-14
  // inside/edge/corner, 3e-14 outside).
  const Lamb3D L(Material{}, paper_load());
  for (auto p : std::vector<std::array<double, 2>>{{{0, 0}},
                                                   {{0.2, 0.1}},
                                                   {{0.5, 0}},
                                                   {{0.5, 0.5}},
                                                   {{1.3, 0.4}},
                                                   {{2, 0}}})
    {
      const double s = L.static_patch_z(p[0], p[1]);
      EXPECT_NEAR(L.heaviside_patch(p[0], p[1], 10.0).heaviside,
                  s,
                  1e-6 * std::abs(s))
        << p[0] << "," << p[1];
    }
  // centre of the paper's square: -(1 - nu)/(2 pi mu) * 4 * 2 * 0.5 asinh(1)
  EXPECT_NEAR(L.static_patch_z(0, 0),
              -0.75 / (2 * M_PI) * 4 * std::asinh(1.0),
              1e-14);
}

TEST(Lamb3D, ArrivalTimes)
{
  // Nothing before the P arrival; J starts continuously at P; a kink at S
  // (one-sided slopes differ by > 0.1); at the Rayleigh arrival the
  // response diverges like (t_R - t)^(-1/2) from below (the scaled value
  // u sqrt(t_R - t) agrees to 1e-3 at 1e-8 and 1e-10 before t_R) and is static
  // right after.
  const Lamb3D L(Material{}, paper_load());
  const double r = 2.0;
  EXPECT_EQ(L.heaviside_point_z(r, 0.9999 * L.p_arrival(r)), 0.0);
  EXPECT_NE(L.heaviside_point_z(r, 1.0001 * L.p_arrival(r)), 0.0);
  EXPECT_NEAR(L.heaviside_point_z(r, 1.0000001 * L.p_arrival(r)), 0.0, 1e-6);
  EXPECT_NEAR(L.p_arrival(r), r / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(L.s_arrival(r), r, 1e-15);
  const double ts = L.s_arrival(r), e = 1e-6;
  const double left =
    (L.heaviside_point_z(r, ts) - L.heaviside_point_z(r, ts - e)) / e;
  const double right =
    (L.heaviside_point_z(r, ts + e) - L.heaviside_point_z(r, ts)) / e;
  EXPECT_GT(std::abs(left - right), 0.1 * std::abs(left));
  const double tr = L.rayleigh_arrival(r);
  EXPECT_NEAR(tr, r / 0.9194016867619, 1e-9);
  const double s1 = L.heaviside_point_z(r, tr - 1e-8) * std::sqrt(1e-8);
  const double s2 = L.heaviside_point_z(r, tr - 1e-10) * std::sqrt(1e-10);
  EXPECT_NEAR(s1, s2, 1e-3 * std::abs(s2));
  EXPECT_GT(s2, 0.0); // the precursor swings up, against the load
  EXPECT_NEAR(L.heaviside_point_z(r, tr + 1e-9), L.static_point_z(r), 1e-12);
}

TEST(Lamb3D, PlaneWaveUnderThePatchAtEarlyTime)
{
  // Under the square, before the first edge signal arrives, the surface
  // moves as a plane P wave: u = -p t / (rho c_p) (exact; tolerance 1e-12,
  // measured 1e-16). This pins the absolute normalisation.
  const Material m = material_with_nu(0.3);
  const Lamb3D   L(m, paper_load());
  for (double t : {0.05, 0.2})
    EXPECT_NEAR(L.heaviside_patch(0.1, -0.05, t, 1.7).heaviside,
                -1.7 * t / (m.rho * m.p_wave_speed()),
                1e-12);
}

TEST(Lamb3D, PatchIntegralTwoIndependentWays)
{
  // Polar quadrature around the receiver with the radial integral in
  // closed form vs adaptive Cartesian quadrature of the point response
  // (1/r and Rayleigh singularities at breakpoints). Tolerance 1e-6
  // relative (measured 1e-14 .. 1e-10).
  const Lamb3D L(Material{}, paper_load());
  for (auto p :
       std::vector<std::array<double, 3>>{{{0.2, 0.1, 0.7}},  // inside
                                          {{0.5, 0.0, 0.7}},  // edge
                                          {{0.5, 0.5, 1.5}},  // corner
                                          {{1.3, 0.4, 1.5}},  // outside
                                          {{2.0, 0.0, 1.5}}}) // outside
    {
      const double a = L.heaviside_patch(p[0], p[1], p[2]).heaviside;
      const double b =
        L.heaviside_patch_cartesian(p[0], p[1], p[2], 1.0, 1e-10);
      EXPECT_NEAR(a, b, 1e-6 * std::abs(b))
        << p[0] << "," << p[1] << " t=" << p[2];
    }
}

TEST(Lamb3D, RampAndRateAreIntegralAndDerivative)
{
  // The closed-form ramp (time integral) and rate (time derivative) of
  // the patch response against quadrature / differences of the Heaviside
  // response. Tolerances 1e-8 (ramp) and 1e-5 (rate, central difference
  // with h = 1e-5 at smooth times).
  const Lamb3D L(Material{}, paper_load());
  for (auto p : std::vector<std::array<double, 2>>{{{0, 0}}, {{1.3, 0.4}}})
    {
      const double t    = 1.9;
      const double ramp = elastosph::analytic::internal::integrate_adaptive(
        [&](double s) { return L.heaviside_patch(p[0], p[1], s).heaviside; },
        0,
        t,
        1e-13,
        1e-11);
      EXPECT_NEAR(L.heaviside_patch(p[0], p[1], t).ramp, ramp, 1e-8);
      const double h    = 1e-5;
      const double rate = (L.heaviside_patch(p[0], p[1], t + h).heaviside -
                           L.heaviside_patch(p[0], p[1], t - h).heaviside) /
                          (2 * h);
      EXPECT_NEAR(L.heaviside_patch(p[0], p[1], t).rate, rate, 1e-5);
    }
  // point load: ramp = int of the Heaviside response (closed forms)
  const double r = 1.2, t = 2.0;
  const double q = elastosph::analytic::internal::integrate_adaptive(
    [&](double s) { return L.heaviside_point_z(r, s); },
    0,
    L.rayleigh_arrival(r),
    1e-14,
    1e-12);
  EXPECT_NEAR(L.ramp_point_z(r, t),
              q + (t - L.rayleigh_arrival(r)) * L.static_point_z(r),
              1e-9);
}

TEST(Lamb3D, TriangleTraceAndBenchmark)
{
  // The paper's scene: velocity = (2/T)[G_H(t) - 2 G_H(t - T/2) + G_H(t - T)],
  // displacement from the ramp. Checks: v = du/dt (central difference,
  // tolerance 1e-6 at smooth times); the values, with T != 2, in
  // TraceIsTheConvolutionOfTheStepResponse. The cost of the 1000-sample trace
  // is printed here and measured in tests/benchmarks (lamb_patch_trace), never
  // asserted as a wall-clock bound.
  const Lamb3D        L(Material{}, paper_load());
  std::vector<double> t(1000);
  for (int i = 0; i < 1000; ++i)
    t[i] = 8.0 * i / 999;
  const auto   start = std::chrono::steady_clock::now();
  const auto   tr    = L.trace(0.0, 0.0, t);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
  RecordProperty("trace_1000_seconds", std::to_string(seconds));
  std::cout << "[measured] 1000-sample patch trace: " << seconds << " s\n";
  // during loading the centre moves down, after T the body is at rest
  EXPECT_LT(tr.velocity_z[100], 0.0);
  EXPECT_NEAR(tr.displacement_z.back(), 0.0, 1e-12);
  const double h = 1e-5;
  for (double s : {0.37, 1.41, 2.63})
    {
      const auto w = L.trace(0.0, 0.0, {s - h, s, s + h});
      EXPECT_NEAR(w.velocity_z[1],
                  (w.displacement_z[2] - w.displacement_z[0]) / (2 * h),
                  1e-6);
    }
}

TEST(Lamb3D, SmoothPulseConvolution)
{
  // C6 bump on the patch (tabulated ramp + Hermite + Gauss) against a
  // direct convolution u = int f'(s) G_H(t - s) ds with adaptive
  // quadrature. Tolerance 2e-6 of the peak (measured ~1e-7).
  const Lamb3D      L(Material{}, paper_load(TimeFunction::c6_bump));
  const TimeHistory f(TimeFunction::c6_bump, 2.0);
  const auto        tr = L.trace(1.3, 0.4, {1.2, 2.5, 3.6});
  for (unsigned int i = 0; i < 3; ++i)
    {
      const double t = tr.time[i];
      const double u = elastosph::analytic::internal::integrate_adaptive(
        [&](double s) {
          return f.first_derivative(s) *
                 L.heaviside_patch(1.3, 0.4, t - s).heaviside;
        },
        0,
        std::min(t, 2.0),
        1e-12,
        1e-10);
      EXPECT_NEAR(tr.displacement_z[i], u, 2e-6 * 0.04) << t;
    }
  // point load, Ricker: v = du/dt (difference, tolerance 1e-5 relative;
  // the values in TraceIsTheConvolutionOfTheStepResponse)
  SurfaceLoad pl = paper_load(TimeFunction::ricker);
  pl.half_width  = 0.0;
  const Lamb3D Lp(Material{}, pl);
  const double h = 1e-5;
  for (double s : {1.0, 3.1})
    {
      const auto w = Lp.trace(2.0, 0.0, {s - h, s, s + h});
      EXPECT_NEAR(w.velocity_z[1],
                  (w.displacement_z[2] - w.displacement_z[0]) / (2 * h),
                  1e-5 * std::max(1.0, std::abs(w.velocity_z[1])));
    }
}

TEST(Lamb3D, TraceIsTheConvolutionOfTheStepResponse)
{
  // The load A f(t) H(t) is A [f(0) H(t) + int_0^t f'(s) H(t - s) ds] in
  // steps, so u(t) = A [f(0) G_H(t) + int_0^t f'(s) G_H(t - s) ds], and,
  // moving the derivative onto f, v(t) = A [f(0) G_H'(t) + f'(0) G_H(t) +
  // int f''(s) G_H(t - s) ds]: quadrature of the step responses
  // heaviside_patch and heaviside_point_z, independent of the traces'
  // closed-form ramps (triangle: A (2/T) [R(t) - 2 R(t - T/2) + R(t - T)])
  // and 24-point Gauss ramp convolutions (point load, smooth pulses).
  // T = 3 and A = 1.7 so that the factors 2/T and A are seen (the paper's
  // T = 2 makes 2/T = 1). Tolerance 1e-10 of the trace's peak (both sides
  // exact up to quadratures of 1e-12; measured <= 2e-12), with the peak
  // asserted, so a zero trace fails.
  const Material m = material_with_nu(0.3);
  for (const bool point : {false, true})
    for (TimeFunction fn :
         {TimeFunction::triangle, TimeFunction::c6_bump, TimeFunction::ricker})
      {
        if (!point && fn != TimeFunction::triangle)
          continue; // the patch's smooth pulses: SmoothPulseConvolution
        SurfaceLoad ld;
        ld.centre        = {{0.1, -0.2}};
        ld.half_width    = point ? 0.0 : 0.5;
        ld.amplitude     = 1.7;
        ld.duration      = 3.0;
        ld.time_function = fn;
        const Lamb3D      L(m, ld);
        const TimeHistory f(fn, ld.duration);
        const double      A      = ld.amplitude;
        const bool        smooth = fn != TimeFunction::triangle;
        for (const auto &p :
             std::vector<std::array<double, 2>>{{{0.25, -0.1}}, {{1.4, 0.2}}})
          {
            if (point && p[0] < 1)
              continue; // one point-load receiver suffices
            const std::string what = std::string(point ? "point " : "patch ") +
                                     to_string(fn) + " at " +
                                     std::to_string(p[0]);
            const double r =
              std::hypot(p[0] - ld.centre[0], p[1] - ld.centre[1]);
            const double tR = L.rayleigh_arrival(r);
            auto         G  = [&](double s) {
              return point ? L.heaviside_point_z(r, s)
                                    : L.heaviside_patch(p[0], p[1], s).heaviside;
            };
            const std::vector<double> times = {1.1, 2.4, 3.3, 4.5};
            const Trace               tr    = L.trace(p[0], p[1], times);
            std::vector<double>       u(times.size()), v(times.size());
            for (std::size_t i = 0; i < times.size(); ++i)
              {
                const double        t      = times[i];
                std::vector<double> breaks = f.kinks();
                // the arrivals: from the point load; on the patch where a
                // front touches an edge line or passes a corner
                std::vector<double> d = {r};
                if (!point)
                  {
                    const double l = ld.half_width;
                    d              = {};
                    for (double X :
                         {ld.centre[0] - l - p[0], ld.centre[0] + l - p[0]})
                      for (double Y :
                           {ld.centre[1] - l - p[1], ld.centre[1] + l - p[1]})
                        d.insert(d.end(),
                                 {std::abs(X), std::abs(Y), std::hypot(X, Y)});
                  }
                for (double dd : d)
                  for (double c :
                       {m.p_wave_speed(), m.s_wave_speed(), L.rayleigh_speed()})
                    breaks.push_back(t - dd / c);
                const double b = std::min(t, f.support_end());
                u[i] =
                  A * (f.value(0) * G(t) +
                       convolve([&](double s) { return f.first_derivative(s); },
                                G,
                                t,
                                b,
                                breaks,
                                point ? tR : -1.0));
                // v for the smooth pulses (here point loads only); the
                // triangle's v is G_H's differences
                if (smooth)
                  v[i] =
                    A *
                    (f.value(0) * L.impulse_point_z(r, t) +
                     f.first_derivative(0) * G(t) +
                     convolve([&](double s) { return f.second_derivative(s); },
                              G,
                              t,
                              b,
                              breaks,
                              point ? tR : -1.0));
              }
            double u_peak = 0, v_peak = 0, u_err = 0, v_err = 0;
            for (std::size_t i = 0; i < times.size(); ++i)
              {
                u_peak = std::max(u_peak, std::abs(u[i]));
                v_peak = std::max(v_peak, std::abs(v[i]));
                u_err  = std::max(u_err, std::abs(tr.displacement_z[i] - u[i]));
                v_err  = std::max(v_err, std::abs(tr.velocity_z[i] - v[i]));
              }
            std::cout << "[measured] " << what << ": u peak " << u_peak
                      << ", error " << u_err / u_peak;
            if (smooth)
              std::cout << "; v peak " << v_peak << ", error "
                        << v_err / v_peak;
            std::cout << "\n";
            EXPECT_GT(u_peak, 0.05) << what;
            EXPECT_LT(u_err, 1e-10 * u_peak) << what;
            if (smooth)
              {
                EXPECT_GT(v_peak, 0.05) << what;
                EXPECT_LT(v_err, 1e-10 * v_peak) << what;
              }
          }
      }
}

TEST(Lamb3D, LambProgramPrintsTheTraces)
{
  // elastosph-lamb's CSV against Lamb3D/Lamb2D::trace with the same,
  // non-default, options (each option changes the trace): 1e-10 relative
  // (it prints 12 digits), and at the uniform times t0 + (t1 - t0) i/(n - 1).
  Material m;
  m.lambda = 2.0;
  m.mu     = 1.0;
  m.rho    = 1.5;
  SurfaceLoad ld;
  ld.centre     = {{0.3, -0.2}};
  ld.half_width = 0.8;
  ld.amplitude  = 1.7;
  ld.duration   = 3.0;
  const std::string common =
    "--lambda 2 --mu 1 --rho 1.5 --amplitude 1.7 --duration 3 ";
  const double t0 = 0.5, t1 = 6.0;
  const long   n     = 12;
  auto         check = [&](const LambRun     &run,
                   const Trace       &ref,
                   const std::string &what) {
    ASSERT_EQ(run.status, 0) << what << ": " << run.output;
    ASSERT_EQ(run.rows.size(), ref.time.size()) << what << ": " << run.output;
    double peak = 0, worst = 0;
    for (std::size_t i = 0; i < ref.time.size(); ++i)
      {
        EXPECT_NEAR(run.rows[i][0], ref.time[i], 1e-11 * ref.time[i]) << what;
        EXPECT_NEAR(run.rows[i][1],
                    ref.displacement_z[i],
                    1e-10 * std::abs(ref.displacement_z[i]))
          << what << " t=" << ref.time[i];
        EXPECT_NEAR(run.rows[i][2],
                    ref.velocity_z[i],
                    1e-10 * std::abs(ref.velocity_z[i]))
          << what << " t=" << ref.time[i];
        peak = std::max(peak, std::abs(ref.displacement_z[i]));
        for (unsigned int c : {1u, 2u})
          {
            const double e = c == 1 ? ref.displacement_z[i] : ref.velocity_z[i];
            if (e != 0)
              worst =
                std::max(worst, std::abs(run.rows[i][c] - e) / std::abs(e));
          }
      }
    std::cout << "[measured] elastosph-lamb " << what << ": peak |u| " << peak
              << ", largest relative difference " << worst << "\n";
    EXPECT_GT(peak, 1e-3) << what; // not a trivial (zero) trace
  };
  std::vector<double> times(n);
  for (long i = 0; i < n; ++i)
    times[i] = t0 + (t1 - t0) * i / (n - 1);
  const std::string sampling = " --t0 0.5 --t1 6 --n 12";

  SurfaceLoad patch   = ld;
  patch.time_function = TimeFunction::c6_bump;
  check(run_lamb(common +
                 "--half-width 0.8 --center 0.3,-0.2 --time-function c6_bump "
                 "--receiver 1.9,0.7" +
                 sampling),
        Lamb3D(m, patch).trace(1.9, 0.7, times),
        "3D patch c6_bump");
  SurfaceLoad point   = ld;
  point.half_width    = 0.0;
  point.time_function = TimeFunction::ricker;
  check(run_lamb(common +
                 "--point --center 0.3,-0.2 --time-function ricker "
                 "--receiver 1.9,0.7" +
                 sampling),
        Lamb3D(m, point).trace(1.9, 0.7, times),
        "3D point ricker");
  SurfaceLoad strip = ld;
  strip.centre      = {{0.3, 0.0}};
  check(run_lamb(common +
                 "--dim 2 --half-width 0.8 --center 0.3 "
                 "--receiver 1.9" +
                 sampling),
        Lamb2D(m, strip).trace(1.9, times),
        "2D strip triangle");

  // Under the square before the first edge signal (nearest edge d = 0.7
  // from the receiver, arriving at d / c_p = 0.43) the surface moves as a
  // plane P wave: u_z = g(t + z/c_p) in z <= 0 and the free-surface
  // condition sigma_zz = (lambda + 2 mu) du_z/dz = rho c_p v_z = -A f(t)
  // give v_z = -A f(t) / (rho c_p); on the triangle's rise f = 2t/T
  // (t <= T/2 = 1.5): u_z = -A t^2 / (rho c_p T), v_z = -2 A t / (rho c_p T).
  const auto plane =
    run_lamb(common + "--half-width 0.8 --center 0.3,-0.2 --receiver 0.4,-0.1 "
                      "--t0 0 --t1 0.4 --n 5");
  ASSERT_EQ(plane.status, 0) << plane.output;
  ASSERT_EQ(plane.rows.size(), 5u) << plane.output;
  const double rc = m.rho * m.p_wave_speed(), T = 3.0, A = 1.7;
  EXPECT_EQ(plane.rows[0][1], 0.0);
  EXPECT_EQ(plane.rows[0][2], 0.0);
  double worst = 0;
  for (std::size_t i = 1; i < 5; ++i)
    {
      const double t = 0.4 * i / 4, u = -A * t * t / (rc * T),
                   v = -2 * A * t / (rc * T);
      EXPECT_NEAR(plane.rows[i][1], u, 1e-10 * std::abs(u)) << "t=" << t;
      EXPECT_NEAR(plane.rows[i][2], v, 1e-10 * std::abs(v)) << "t=" << t;
      worst = std::max({worst,
                        std::abs(plane.rows[i][1] / u - 1),
                        std::abs(plane.rows[i][2] / v - 1)});
    }
  std::cout << "[measured] elastosph-lamb plane wave: largest relative "
               "difference "
            << worst << "\n";

  // A missing receiver is an error (status 2) that names the option.
  const auto bad = run_lamb("--dim 3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--receiver is required"), std::string::npos)
    << bad.output;
  // So are arguments it used to take silently: a second receiver (it
  // replaced the first), a 2D centre off the surface line (its y was
  // dropped), a receiver at nan (zeros), a negative lambda (named as a
  // Poisson ratio of -inf), a receiver at a point load (named as a class).
  for (const auto &[args, words] :
       std::vector<std::pair<std::string, std::string>>{
         {"--receiver 2,0 --receiver 1,0", "--receiver given twice"},
         {"--dim 2 --center 0,3 --receiver 1", "--center: in 2D"},
         {"--receiver nan,0", "not a finite number"},
         {"--lambda -1 --receiver 2,0", "--lambda: must be >= 0"},
         {"--point --receiver 0,0", "--receiver: at the point"}})
    {
      const auto refused = run_lamb(args);
      EXPECT_EQ(refused.status, 2) << args;
      EXPECT_NE(refused.output.find(words), std::string::npos)
        << args << ": " << refused.output;
    }
  // The 2D vertical component is y, as in the main program's files.
  const auto strip_header = run_lamb("--dim 2 --receiver 1 --n 2");
  EXPECT_EQ(strip_header.output.rfind("t,uy,vy\n", 0), 0u)
    << strip_header.output;
}

TEST(Lamb3D, InvalidInputThrows)
{
  Material bad;
  bad.mu = 0;
  EXPECT_THROW(Lamb3D(bad, paper_load()), std::invalid_argument);
  Material neg;
  neg.lambda = -0.9; // nu < 0
  EXPECT_THROW(Lamb3D(neg, paper_load()), std::invalid_argument);
  SurfaceLoad pl = paper_load();
  pl.half_width  = 0;
  const Lamb3D L(Material{}, pl);
  EXPECT_THROW(L.trace(0, 0, {1.0}), std::invalid_argument);
}

TEST(LambReference, ResampleIsExactForCubicsInTime)
{
  // The computed traces are resampled to the reference times by cubic
  // Lagrange interpolation (linear interpolation would be a measurement
  // error of 0.002 at dt = 0.033 on the Lamb scene): a cubic in time on
  // uneven samples comes back exact, a quartic with the interpolation
  // error of its fourth derivative, and times outside the samples hold the
  // end values.
  const auto cubic   = [](const double t) { return t * t * t - 2 * t + 1; };
  const auto quartic = [](const double t) { return t * t * t * t; };
  elastosph::ReceiverSeries<3> series{std::vector<dealii::Point<3>>(1)};
  std::vector<double>          sample_times;
  for (double t = 0; t <= 2.0; t += 0.1 + 0.05 * std::sin(7 * t))
    sample_times.push_back(t);
  for (const double t : sample_times)
    {
      dealii::Tensor<1, 3> u, v;
      u[2] = cubic(t);
      v[2] = quartic(t);
      series.add_sample(t, {u}, {v});
    }
  std::vector<double> times;
  for (unsigned int k = 0; k <= 300; ++k)
    times.push_back(-0.1 + k * 0.01);
  const auto   out         = elastosph::resample(series, times);
  const double t_end       = sample_times.back();
  double       worst_cubic = 0, worst_quartic = 0;
  for (unsigned int k = 0; k < times.size(); ++k)
    {
      const double t = std::clamp(times[k], 0.0, t_end);
      worst_cubic =
        std::max(worst_cubic, std::abs(out.displacement(0, k)[2] - cubic(t)));
      worst_quartic =
        std::max(worst_quartic, std::abs(out.velocity(0, k)[2] - quartic(t)));
    }
  // Gaps h <= 0.15: the quartic's error is |prod (t - t_i)| <= 6 h^4 =
  // 3e-3 (one-sided at the ends) and not zero.
  EXPECT_LT(worst_cubic, 1e-12);
  EXPECT_GT(worst_quartic, 1e-7);
  EXPECT_LT(worst_quartic, 3.1e-3);
}

// Causality: nothing reaches a receiver before the P wave from the load's
// nearest point, so the traces are exactly zero there (the quadratures
// left round-off of 1e-17, which relative error measures divided by), and
// the signal starts right after it; 2D (strip) likewise.
TEST(Lamb3D, ExactlyZeroBeforeTheFirstArrival)
{
  const double cp = std::sqrt(3.);
  for (const auto f :
       {TimeFunction::triangle, TimeFunction::c6_bump, TimeFunction::ricker})
    {
      const Lamb3D L(Material{}, paper_load(f));
      // (3, 1): nearest load point (0.5, 0.5), distance hypot(2.5, 0.5).
      const double t_a = std::hypot(2.5, 0.5) / cp;
      const auto   tr  = L.trace(3, 1, {0.2, 0.5 * t_a, t_a - 1e-3, t_a + 0.4});
      for (unsigned int i = 0; i < 3; ++i)
        {
          EXPECT_EQ(tr.displacement_z[i], 0.0);
          EXPECT_EQ(tr.velocity_z[i], 0.0);
        }
      EXPECT_GT(std::abs(tr.velocity_z[3]), 1e-8);
      const Lamb2D L2(Material{}, paper_load(f));
      const double t2  = 2.5 / cp;
      const auto   tr2 = L2.trace(3, {0.2, t2 - 1e-3, t2 + 0.4});
      for (unsigned int i = 0; i < 2; ++i)
        EXPECT_EQ(tr2.velocity_z[i], 0.0);
      EXPECT_GT(std::abs(tr2.velocity_z[2]), 1e-8);
    }
  // A negative half width is a point load: its P wave arrives at r / c_p.
  SurfaceLoad point = paper_load(TimeFunction::c6_bump);
  point.half_width  = -0.5;
  const auto tr     = Lamb3D(Material{}, point).trace(2, 0, {2 / cp + 0.3});
  EXPECT_GT(std::abs(tr.velocity_z[0]), 1e-8);
}
