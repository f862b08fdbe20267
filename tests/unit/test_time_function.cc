// Time functions of the analytic references: values, derivatives, parsing;
// prescribed functions continued before t = 0.
#include <elastosph/analytic/time_function.h>
#include <elastosph/base/before_start.h>

#include <deal.II/base/tensor.h>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace elastosph::analytic;

namespace
{
  // Central difference of derivative n-1 (tolerances below allow for it).
  double
  fd(const TimeHistory &f, double t, unsigned int n, double h = 2e-6)
  {
    return (f.derivative(t + h, n - 1) - f.derivative(t - h, n - 1)) / (2 * h);
  }
} // namespace

TEST(TimeFunction, ParseAndNames)
{
  EXPECT_EQ(parse_time_function("triangle"), TimeFunction::triangle);
  EXPECT_EQ(parse_time_function("C6-bump"), TimeFunction::c6_bump);
  EXPECT_EQ(parse_time_function("c6"), TimeFunction::c6_bump);
  EXPECT_EQ(parse_time_function("c6 bump"), TimeFunction::c6_bump);
  EXPECT_EQ(parse_time_function("Ricker"), TimeFunction::ricker);
  EXPECT_EQ(to_string(TimeFunction::c6_bump), "c6_bump");
  try
    {
      parse_time_function("gauss");
      FAIL() << "no exception";
    }
  catch (const std::invalid_argument &e)
    {
      // the message must name the allowed values
      EXPECT_NE(std::string(e.what()).find("triangle, c6_bump, ricker"),
                std::string::npos);
    }
  EXPECT_THROW(TimeHistory(TimeFunction::triangle, 0.0), std::invalid_argument);
}

TEST(TimeFunction, TriangleIsThePapersPulse)
{
  // paper: f = t on [0,1), 2 - t on [1,2) for T = 2 (exact arithmetic)
  const TimeHistory f(TimeFunction::triangle, 2.0);
  for (double t : {0.0, 0.25, 0.9, 1.0, 1.5, 1.99})
    EXPECT_DOUBLE_EQ(f.value(t), t < 1 ? t : 2 - t);
  EXPECT_EQ(f.value(-0.1), 0.0);
  EXPECT_EQ(f.value(2.5), 0.0);
  EXPECT_DOUBLE_EQ(f.first_derivative(0.5), 1.0);
  EXPECT_DOUBLE_EQ(f.first_derivative(1.5), -1.0);
  EXPECT_EQ(f.second_derivative(0.5), 0.0);
  const auto k = f.kinks();
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0], 0.0);
  EXPECT_EQ(k[1], 1.0);
  EXPECT_EQ(k[2], 2.0);
}

TEST(TimeFunction, C6BumpValuesAndDerivatives)
{
  const double      T = 1.7;
  const TimeHistory f(TimeFunction::c6_bump, T);
  EXPECT_NEAR(f.value(0.5 * T), 1.0, 1e-14); // 16384 / 4^7 = 1
  EXPECT_NEAR(f.first_derivative(0.5 * T), 0.0, 1e-12);
  EXPECT_EQ(f.value(0.0), 0.0);
  EXPECT_EQ(f.value(T + 1e-9), 0.0);
  // derivatives 1..3 against central differences, relative 1e-6
  for (double t : {0.2, 0.61, 1.1, 1.5})
    for (unsigned int n = 1; n <= 3; ++n)
      EXPECT_NEAR(f.derivative(t, n),
                  fd(f, t, n),
                  1e-6 * (1.0 + std::abs(f.derivative(t, n))))
        << "t=" << t << " n=" << n;
  const double direct = 16384 * std::pow(0.3 / T, 7) * std::pow(1 - 0.3 / T, 7);
  EXPECT_NEAR(f.value(0.3), direct, 1e-14);
}

TEST(TimeFunction, RickerValuesAndDerivatives)
{
  const double      T = 2.0;
  const TimeHistory f(TimeFunction::ricker, T);
  EXPECT_NEAR(f.value(1.0), 1.0, 1e-15);
  // documented switch-on value f(0) = (1 - 2 pi^2) exp(-pi^2)
  EXPECT_NEAR(f.value(0.0),
              (1 - 2 * M_PI * M_PI) * std::exp(-M_PI * M_PI),
              1e-15);
  EXPECT_EQ(f.value(-1e-9), 0.0);
  for (double t : {0.3, 0.8, 1.0, 1.3, 2.2})
    for (unsigned int n = 1; n <= 3; ++n)
      EXPECT_NEAR(f.derivative(t, n),
                  fd(f, t, n),
                  1e-6 * (1.0 + std::abs(f.derivative(t, n))))
        << "t=" << t << " n=" << n;
  // beyond the effective support everything is negligible (< 1e-12 of
  // the peaks, which are O(1) to O(1e2))
  for (unsigned int n = 0; n <= 3; ++n)
    EXPECT_LT(std::abs(f.derivative(f.effective_support_end(), n)), 1e-10);
  EXPECT_TRUE(std::isinf(f.support_end()));
  EXPECT_TRUE(f.kinks().empty());
}

// A prescribed function undefined before t = 0 continues as
// f(-s) = 2 f(0) - f(s), which keeps its first derivative at 0 (so the
// start's u^{-1} is second order for any smooth g); one defined there is
// left alone, and so are values at t >= 0.
TEST(TimeFunction, ContinuedBeforeStart)
{
  using elastosph::continued_before_start;
  const auto root = [](const double t) { return 1 + std::sqrt(t); };
  EXPECT_DOUBLE_EQ(continued_before_start(root, 0.25), 1.5);
  EXPECT_DOUBLE_EQ(continued_before_start(root, -0.25), 0.5);
  const auto cubic = [](const double t) { return t * t * t - t; };
  EXPECT_DOUBLE_EQ(continued_before_start(cubic, -0.5), 0.375);
  // Linear in t before 0 for a function linear after it: the same line.
  const auto line = [](const double t) {
    return t < 0 ? std::nan("") : 3 - 2 * t;
  };
  EXPECT_DOUBLE_EQ(continued_before_start(line, -0.75), 4.5);
  // Vectors: continued as a whole when any component is undefined.
  const auto vector = [](const double t) {
    return dealii::Tensor<1, 2>({std::exp(t), std::sqrt(t)});
  };
  const dealii::Tensor<1, 2> v = continued_before_start(vector, -2.0);
  EXPECT_DOUBLE_EQ(v[0], 2 - std::exp(2.0));
  EXPECT_DOUBLE_EQ(v[1], -std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(continued_before_start(vector, 2.0)[1], std::sqrt(2.0));
}
