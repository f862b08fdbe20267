// The Lamb scene end to end with SPH against the exact solution: the
// paper's scheme at its own resolution (errors pinned from measurement so
// they can only get better), the consistent and the default scheme under
// refinement.
#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/sph/sph_solver.h>

#include "sph_test_tools.h"
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <vector>

using namespace elastosph;
using elastosph_test::lamb_errors;
using elastosph_test::lamb_vz_errors;

TEST(SPHLamb, PaperSchemeAtItsOwnResolution)
{
  // The seed's scheme and scene (spacing 0.5, triangle pulse, filter 0.1,
  // deconvolution), window up to the first far-face reflection.
  const auto sharp = lamb_errors("", true);
  const auto raw   = lamb_errors("", false);
  std::cout << "[measured] paper's scheme, spacing 0.5: rel. L2 of v_z "
            << "(sharpened) centre " << sharp.first << ", (2,0,0) "
            << sharp.second << "; raw " << raw.first << ", " << raw.second
            << "\n";
  // Measured 0.758 / 0.586 sharpened, 0.343 / 0.750 raw (traces resampled
  // cubically to the reference times; linearly: 0.706 / 0.592, 0.358 /
  // 0.755); 5 % margin.
  EXPECT_LT(sharp.first, 0.80);
  EXPECT_LT(sharp.second, 0.62);
  EXPECT_LT(raw.first, 0.38);
  EXPECT_LT(raw.second, 0.79);
}

namespace
{
  using Errors = std::pair<double, double>; ///< v_z errors centre, (2,0,0)

  // The SPH section for particle spacing @p s with h = s.
  std::string
  spacing_lines(const double s)
  {
    std::ostringstream sph;
    sph << "subsection SPH\n set Particle spacing = " << s
        << "\n set Smoothing length = " << s << "\nend\n";
    return sph.str();
  }

  // Smooth pulse (C6 bump, T = 2), raw output, h = spacing, at each of
  // @p spacings with @p scheme; prints the errors and the observed orders.
  std::vector<Errors>
  refine(const std::string &scheme, const std::vector<double> &spacings)
  {
    const std::string common =
      "subsection SPH\n set Scheme = " + scheme +
      "\nend\n"
      "subsection Surface load\n set Time function = c6 bump\nend\n"
      "subsection Time\n set End time = 6\nend\n";
    std::vector<Errors> e;
    for (const double s : spacings)
      {
        e.push_back(lamb_errors(common + spacing_lines(s), false));
        std::cout << "[measured] " << scheme << ", c6 bump, spacing " << s
                  << ": rel. L2 of v_z centre " << e.back().first
                  << ", (2,0,0) " << e.back().second;
        if (e.size() > 1)
          std::cout << "; observed orders "
                    << std::log2(e[e.size() - 2].first / e.back().first) << ", "
                    << std::log2(e[e.size() - 2].second / e.back().second);
        std::cout << "\n";
      }
    return e;
  }

  double
  order(const double coarse, const double fine)
  {
    return std::log2(coarse / fine);
  }
} // namespace

TEST(SPHLamb, ConsistentSchemeConverges)
{
  // No filter (the consistent scheme's default).
  const auto e = refine("consistent", {0.5, 0.25});
  // Measured 0.828 -> 0.223 and 0.816 -> 0.361 (0.125: 0.056, 0.153).
  EXPECT_LT(e[1].first, 0.24);
  EXPECT_LT(e[1].second, 0.38);
  EXPECT_GT(order(e[0].first, e[1].first), 1.5);
  EXPECT_GT(order(e[0].second, e[1].second), 1.0);
}

TEST(SPHLamb, DefaultSchemeConverges)
{
  // The default scheme (summation by parts, order 6, the optimised closure
  // at the free face, fourth-order time), 0.5 -> 0.25 -> 0.125 (2.5 s).
  const auto e = refine("summation by parts", {0.5, 0.25, 0.125});
  // Measured here (End time 6) 0.634 -> 0.0906 -> 0.00766 at the centre
  // and 0.262 -> 0.147 -> 0.00714 at (2,0,0), as in the benchmark's run to
  // 8 to three digits: orders 2.81, 3.56 and 0.84, 4.36 (the first step at
  // the surface point is pre-asymptotic for every method,
  // doc/benchmarks.md); session 5's closure has 0.0113 / 0.0265 at 0.125.
  // About 10 % margin on the finest errors.
  EXPECT_LT(e[2].first, 0.0085);
  EXPECT_LT(e[2].second, 0.008);
  EXPECT_GT(order(e[0].first, e[1].first), 2.5);
  EXPECT_GT(order(e[1].first, e[2].first), 2.5);
  EXPECT_GT(order(e[0].second, e[1].second), 0.7);
  EXPECT_GT(order(e[1].second, e[2].second), 3.0);
}

TEST(SPHLamb, DefaultSchemeFirstStepOverTheWholeTrace)
{
  // Issue 8's target over the window of its own table, t in [0, 6], which
  // the paper's 7 x 7 x 7 box cannot give (its faces reflect into the
  // window): the box of prm/benchmarks/lamb_3d_layer.prm, enlarged by a
  // damping layer of 1.5 on the transmitting sides (2 below), the seven
  // surface receivers of the Lamb sweeps, spacing 0.5 -> 0.25 (1 s).
  const std::string scene =
    "subsection SPH\n set Scheme = summation by parts\nend\n"
    "subsection Surface load\n set Time function = c6 bump\nend\n"
    "subsection Time\n set End time = 6\nend\n"
    "subsection Geometry\n set Lower corner = -5, -5, -9\n"
    " set Upper corner = 5, 5, 0\nend\n"
    "subsection Boundary conditions\n set Damping layer width = 1.5\nend\n"
    "subsection Receivers\n set Points = 0, 0, 0; 2, 0, 0; 1, 0, 0; "
    "1.5, 0, 0; 1.5, 1.5, 0; 2, 1, 0; 1, 1, 0\n"
    " set Error window end = 6\nend\n";
  std::vector<std::vector<double>> e;
  for (const double s : {0.5, 0.25})
    e.push_back(lamb_vz_errors(scene + spacing_lines(s), false));
  ASSERT_EQ(e[0].size(), 7u);
  ASSERT_EQ(e[1].size(), 7u);
  // Measured (here and in the sweep): orders 2.87, 1.56, 2.05, 2.33, 1.85,
  // 2.05, 2.56 at r0-r6; at spacing 0.25 0.088 at the centre and
  // 0.081-0.125 outside. On the 7 x 7 x 7 box with the short window the
  // same step has 0.32-0.84 at three of these (DefaultSchemeConverges).
  for (unsigned int r = 0; r < 7; ++r)
    {
      std::cout << "[measured] receiver " << r << ": " << e[0][r] << " -> "
                << e[1][r] << ", order " << order(e[0][r], e[1][r]) << "\n";
      EXPECT_GT(order(e[0][r], e[1][r]), 1.5) << "receiver " << r;
      EXPECT_LT(e[1][r], 0.135) << "receiver " << r;
    }
}

TEST(SPHLamb, DefaultSchemeWithOtherMaterials)
{
  // Density and Lame parameters other than 1, against the exact solution
  // of that material, with the pulse and the run stretched by 1 / c_s so
  // that each spacing resolves the waves as with the unit material.
  const auto run =
    [](const double rho, const double lambda, const double mu, const double s) {
      const double       stretch = 1 / std::sqrt(mu / rho);
      std::ostringstream text;
      text << "subsection SPH\n set Scheme = summation by parts\nend\n"
           << "subsection Material\n set Density = " << rho
           << "\n set Lame lambda = " << lambda << "\n set Lame mu = " << mu
           << "\nend\nsubsection Surface load\n set Time function = c6 bump\n"
           << " set Pulse duration = " << 2 * stretch << "\nend\n"
           << "subsection Time\n set End time = " << 6 * stretch << "\nend\n";
      return lamb_errors(text.str() + spacing_lines(s), false);
    };
  // (a) Similarity: rho = 2.3, lambda = mu = 0.7 is the unit material with
  // time stretched by 1 / c_s = 1.81; the discrete run is the same run
  // (dt = Pulse duration / 16 at this spacing), so its errors must be the
  // unit material's. A solver or reference that used rho, lambda or mu
  // inconsistently would move the arrivals and score about 1.
  const Errors unit    = run(1, 1, 1, 0.25);
  const Errors similar = run(2.3, 0.7, 0.7, 0.25);
  std::cout << "[measured] unit material " << unit.first << " / " << unit.second
            << ", rho 2.3, lambda = mu = 0.7 " << similar.first << " / "
            << similar.second << " (centre / (2,0,0))\n";
  EXPECT_NEAR(similar.first, unit.first, 1e-4 * unit.first);
  EXPECT_NEAR(similar.second, unit.second, 1e-4 * unit.second);
  // (b) Another Poisson ratio (lambda 1.9, mu 0.7: 0.365, c_p / c_s =
  // 2.17). Measured at the centre 0.414 -> 0.0220 -> 0.0087, at (2, 0, 0)
  // 0.461 -> 0.718 -> 0.0173 (FEM Q4 on cells of 0.5: 0.0043 / 0.027).
  // At (2, 0, 0) the window ends when the reflected P arrives, which with
  // the faster P now is before the Rayleigh pulse: it holds the P and S
  // fronts, where the exact v_z is small, and at 0.25 the early wiggle of
  // the discrete Rayleigh wave at 4-5 particles per wavelength
  // (doc/benchmarks.md, "What the error at 0.25 is made of") dominates it.
  std::vector<Errors> e;
  for (const double s : {0.5, 0.25, 0.125})
    e.push_back(run(2.3, 1.9, 0.7, s));
  std::cout << "[measured] rho 2.3, lambda 1.9, mu 0.7: centre " << e[0].first
            << " -> " << e[1].first << " -> " << e[2].first << ", (2,0,0) "
            << e[0].second << " -> " << e[1].second << " -> " << e[2].second
            << "\n";
  EXPECT_LT(e[2].first, 0.01);
  EXPECT_LT(e[2].second, 0.02);
  EXPECT_GT(order(e[0].first, e[1].first), 3.0);
  EXPECT_GT(order(e[1].first, e[2].first), 1.0);
}

namespace
{
  // v_y errors of the default scheme on a 2D Lamb scene (plane strain, the
  // strip load |x| <= 0.5 with the c6 bump of duration 2, an 8 x 4 box with
  // transmitting sides and bottom, t in [0, 4]) against the exact Lamb2D
  // solution, at the receivers of @p points.
  std::vector<double>
  lamb_2d_vy_errors(const std::string &spacing, const std::string &points)
  {
    using namespace elastosph;
    const Scene scene = read_scene_from_string(
      "set Dimension = 2\n"
      "subsection Geometry\n set Lower corner = -4, -4\n"
      " set Upper corner = 4, 0\nend\n"
      "subsection SPH\n set Particle spacing = " +
        spacing +
        "\nend\n"
        "subsection Boundary conditions\n set Free = 3\n"
        " set Transmitting = 0, 1, 2\nend\n"
        "subsection Surface load\n set Boundary id = 3\n set Center = 0, 0\n"
        " set Half width = 0.5\n set Time function = c6 bump\n"
        " set Pulse duration = 2\nend\n"
        "subsection Time\n set End time = 4\nend\n"
        "subsection Receivers\n set Points = " +
        points + "\nend\n",
      "lamb_2d.prm");
    // Every 0.02.
    return elastosph_test::lamb_vertical_velocity_errors<2>(scene, false, 200);
  }
} // namespace

// The 2D default scheme against the exact plane-strain Lamb solution: the
// v_y error at surface points on particles falls with an observed order of
// at least 1.5 from spacing 0.25 to 0.125, and a receiver between
// particles (quadratic moving least squares) reads within 2.5x of the
// error on a particle (its Shepard average read 8x: 0.038 against 0.0048
// at spacing 0.125).
TEST(SPHLamb, TwoDimensionalDefaultSchemeAgainstTheExactSolution)
{
  const std::string points = "0, 0; 1, 0; 2, 0; 1.0625, 0; 1.03, 0";
  const auto        coarse = lamb_2d_vy_errors("0.25", points);
  const auto        fine   = lamb_2d_vy_errors("0.125", points);
  ASSERT_EQ(coarse.size(), 5u);
  ASSERT_EQ(fine.size(), 5u);
  for (unsigned int r = 0; r < 5; ++r)
    std::cout << "[measured] receiver " << r << ": v_y error " << coarse[r]
              << " -> " << fine[r] << ", order "
              << std::log2(coarse[r] / fine[r]) << "\n";
  for (unsigned int r = 0; r < 3; ++r)
    {
      EXPECT_LT(fine[r], 0.02) << r;
      EXPECT_GE(std::log2(coarse[r] / fine[r]), 1.5) << r;
    }
  for (unsigned int r = 3; r < 5; ++r)
    EXPECT_LT(fine[r], 2.5 * fine[1]) << r;
}
