// Error measures of issue 4 on synthetic traces with a known scale and
// shift, the default window end and the errors.csv format.
#include <elastosph/analysis/error_measures.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

using namespace elastosph::analysis;

namespace
{
  std::vector<double>
  pulse(const std::vector<double> &t, double shift, double scale)
  {
    std::vector<double> out;
    for (double s : t)
      {
        const double x = (s - 2.0 - shift) / 0.25;
        out.push_back(scale * (1 - 2 * x * x) * std::exp(-x * x));
      }
    return out;
  }

  std::vector<double>
  grid(double dt, double t1)
  {
    std::vector<double> t;
    for (int i = 0; i * dt <= t1 + 1e-12; ++i)
      t.push_back(i * dt);
    return t;
  }
} // namespace

TEST(ErrorMeasures, KnownScale)
{
  // c = 1.1 r: rel_l2 = rel_max = 0.1, correlation 1, shift 0 (1e-12).
  const auto t = grid(0.01, 5.0);
  const auto r = pulse(t, 0, 1), c = pulse(t, 0, 1.1);
  const auto m = compare_traces(t, r, c, 0, 5);
  EXPECT_NEAR(m.rel_l2, 0.1, 1e-12);
  EXPECT_NEAR(m.rel_max, 0.1, 1e-12);
  EXPECT_NEAR(m.correlation, 1.0, 1e-12);
  EXPECT_NEAR(m.time_shift, 0.0, 1e-12);
  // a negative factor anticorrelates
  EXPECT_NEAR(correlation_coefficient(t, r, pulse(t, 0, -2), 0, 5),
              -1.0,
              1e-12);
}

TEST(ErrorMeasures, KnownShift)
{
  // c(t) = r(t - d): the cross-correlation peak is at +d (computed later),
  // found below one sample (dt = 0.01) by the parabola: tolerance 5e-4
  // (measured ~1e-4); negative and whole-sample shifts too.
  const auto t = grid(0.01, 5.0);
  const auto r = pulse(t, 0, 1);
  for (double d : {0.0337, -0.0512, 0.02, 0.1234})
    {
      const auto c = pulse(t, d, 0.7);
      EXPECT_NEAR(time_shift(t, r, c, 0, 5), d, 5e-4) << d;
    }
  // A reference that is zero over the window (no wave arrived yet) has no
  // shift (the first lag, -5, came out before), nor has a zero trace.
  const std::vector<double> zero(t.size(), 0.0);
  EXPECT_TRUE(std::isnan(time_shift(t, zero, r, 0, 5)));
  EXPECT_TRUE(std::isnan(time_shift(t, r, zero, 0, 5)));
  // A small shift d lowers the zero-lag correlation below 1, and the L2
  // error is d |r'| / |r| to first order: for g(x) = (1 - 2 x^2) e^{-x^2},
  // x = (t - 2) / 0.25, the Gaussian moments give int g^2 = 3/4 sqrt(pi/2)
  // and int g'^2 = 15/4 sqrt(pi/2), so |r'| / |r| = sqrt(5) / 0.25 (the
  // d^2 term is orthogonal to r': second order).
  const auto c1 = pulse(t, 0.01, 1), c2 = pulse(t, 0.05, 1);
  EXPECT_GT(correlation_coefficient(t, r, c1, 0, 5),
            correlation_coefficient(t, r, c2, 0, 5));
  const double slope = std::sqrt(5.0) / 0.25;
  EXPECT_NEAR(relative_l2_error(t, r, c1, 0, 5),
              0.01 * slope,
              0.01 * 0.01 * slope);
  EXPECT_NEAR(relative_l2_error(t, r, c2, 0, 5),
              0.05 * slope,
              0.2 * 0.05 * slope);
}

TEST(ErrorMeasures, WindowAndTrapezoid)
{
  // Differences outside [t0, t1] are ignored; the L2 error is trapezoidal
  // in t (exact for piecewise-linear squares on a non-uniform grid here).
  const std::vector<double> t = {0, 0.5, 1.5, 2.0, 3.0};
  const std::vector<double> r = {1, 1, 1, 1, 1};
  const std::vector<double> c = {1, 1.2, 1.2, 1, 9};
  // window [0, 2]: int (c-r)^2 = 0.04*(0.25 + 1.0 + 0.25)... trapezoid:
  // intervals 0.5, 1.0, 0.5 with end values (0,.04), (.04,.04), (.04,0)
  const double num = 0.5 * 0.5 * 0.04 + 1.0 * 0.04 + 0.5 * 0.5 * 0.04;
  EXPECT_NEAR(relative_l2_error(t, r, c, 0, 2), std::sqrt(num / 2.0), 1e-14);
  EXPECT_NEAR(relative_max_error(t, r, c, 0, 2), 0.2, 1e-14);
  EXPECT_NEAR(relative_max_error(t, r, c, 0, 3), 8.0, 1e-14);
  EXPECT_THROW(relative_l2_error(t, r, c, 5, 6), std::invalid_argument);
  EXPECT_THROW(relative_l2_error(t, r, {1, 2}, 0, 2), std::invalid_argument);
  EXPECT_THROW(time_shift(t, r, c, 0, 3), std::invalid_argument); // non-uniform
}

// A zero reference has no relative error: infinite against a signal and
// undefined (NaN) against another zero trace, which read 0 (a perfect
// score) before session 24.
TEST(ErrorMeasures, ZeroReference)
{
  const std::vector<double> t = {0, 1, 2}, zero = {0, 0, 0}, c = {0, 1e-9, 0};
  EXPECT_TRUE(std::isinf(relative_l2_error(t, zero, c, 0, 2)));
  EXPECT_TRUE(std::isinf(relative_max_error(t, zero, c, 0, 2)));
  EXPECT_TRUE(std::isnan(relative_l2_error(t, zero, zero, 0, 2)));
  EXPECT_TRUE(std::isnan(relative_max_error(t, zero, zero, 0, 2)));
  EXPECT_DOUBLE_EQ(relative_l2_error(t, c, c, 0, 2), 0.0);
}

TEST(ErrorMeasures, FirstReflectionTime)
{
  // The paper's 7 x 7 x 7 box with the free surface on top, source at the
  // load centre (0,0,0), receiver at (2,0,0): nearest reflector is the
  // +x face at 3.5, path = |s - (5,0,0)| = 5, so t = 5 / c_p. Exact.
  const double cp = std::sqrt(3.0);
  EXPECT_NEAR(first_reflection_time(cp,
                                    {0, 0, 0},
                                    {2, 0, 0},
                                    {-3.5, -3.5, -7},
                                    {3.5, 3.5, 0}),
              5 / cp,
              1e-14);
  // receiver at the centre: all four sides at 3.5 -> 7 / c_p
  EXPECT_NEAR(first_reflection_time(cp,
                                    {0, 0, 0},
                                    {0, 0, 0},
                                    {-3.5, -3.5, -7},
                                    {3.5, 3.5, 0}),
              7 / cp,
              1e-14);
  // only the bottom reflects: 2 * 7 = 14
  EXPECT_NEAR(first_reflection_time(cp,
                                    {0, 0, 0},
                                    {0, 0, 0},
                                    {-3.5, -3.5, -7},
                                    {3.5, 3.5, 0},
                                    {false, false, false, false, true, false}),
              14 / cp,
              1e-14);
  // 2D: box [-4, 6] x [-3, 0], source 0, receiver 1: -x gives 9, +x 11,
  // the bottom |(0,0) - (1,-6)| = sqrt(37), the shortest
  EXPECT_NEAR(first_reflection_time(1.0, {0, 0}, {1, 0}, {-4, -3}, {6, 0}),
              std::sqrt(37.0),
              1e-14);
  EXPECT_THROW(first_reflection_time(1.0, {0}, {1}, {0}, {1}),
               std::invalid_argument);
}

TEST(ErrorMeasures, CsvFormat)
{
  std::ostringstream out;
  ErrorRow           row;
  row.method       = "sph";
  row.receiver     = "centre";
  row.component    = "vz";
  row.rel_l2       = 0.125;
  row.rel_max      = 0.25;
  row.time_shift   = -0.5;
  row.correlation  = 0.99;
  row.window_start = 0;
  row.window_end   = 4;
  ErrorRow quoted  = row;
  quoted.receiver  = "a,b";
  write_error_csv(out, {row, quoted});
  EXPECT_EQ(out.str(),
            "method,receiver,component,rel_l2,rel_max,time_shift,correlation,"
            "window_start,window_end\n"
            "sph,centre,vz,0.125,0.25,-0.5,0.98999999999999999,0,4\n"
            "sph,\"a,b\",vz,0.125,0.25,-0.5,0.98999999999999999,0,4\n");
}
