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

using namespace elastosph;
using elastosph_test::lamb_errors;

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
  // Measured 0.706 / 0.592 sharpened, 0.358 / 0.755 raw; 5 % margin.
  EXPECT_LT(sharp.first, 0.74);
  EXPECT_LT(sharp.second, 0.62);
  EXPECT_LT(raw.first, 0.38);
  EXPECT_LT(raw.second, 0.79);
}

namespace
{
  struct Refinement
  {
    std::pair<double, double> coarse, fine; ///< v_z errors centre, (2,0,0)
  };

  // Smooth pulse (C6 bump, T = 2), raw output, h = spacing, spacing 0.5 ->
  // 0.25 with @p scheme; prints the errors and the observed orders.
  Refinement
  refine(const std::string &scheme)
  {
    const std::string common =
      "subsection SPH\n set Scheme = " + scheme +
      "\nend\n"
      "subsection Surface load\n set Time function = c6 bump\nend\n"
      "subsection Time\n set End time = 6\nend\n";
    Refinement r;
    r.coarse = lamb_errors(common + "subsection SPH\n set Particle spacing = "
                                    "0.5\n set Smoothing length = 0.5\nend\n",
                           false);
    r.fine   = lamb_errors(common + "subsection SPH\n set Particle spacing = "
                                    "0.25\n set Smoothing length = 0.25\nend\n",
                         false);
    std::cout << "[measured] " << scheme << ", c6 bump: rel. L2 of v_z centre "
              << r.coarse.first << " -> " << r.fine.first << ", (2,0,0) "
              << r.coarse.second << " -> " << r.fine.second
              << " (spacing 0.5 -> 0.25); observed orders "
              << std::log2(r.coarse.first / r.fine.first) << ", "
              << std::log2(r.coarse.second / r.fine.second) << "\n";
    return r;
  }
} // namespace

TEST(SPHLamb, ConsistentSchemeConverges)
{
  // No filter (the consistent scheme's default).
  const auto r = refine("consistent");
  // Measured 0.828 -> 0.223 and 0.816 -> 0.361 (0.125: 0.056, 0.153).
  EXPECT_LT(r.fine.first, 0.24);
  EXPECT_LT(r.fine.second, 0.38);
  EXPECT_GT(std::log2(r.coarse.first / r.fine.first), 1.5);
  EXPECT_GT(std::log2(r.coarse.second / r.fine.second), 1.0);
}

TEST(SPHLamb, DefaultSchemeConverges)
{
  // The default scheme (summation by parts, order 6, fourth-order time).
  const auto r = refine("summation by parts");
  // Measured (end time 8, the same windows) 0.726 -> 0.058 and 0.397 ->
  // 0.162; 0.125: 0.0145 / 0.031 (doc/benchmarks.md).
  EXPECT_LT(r.fine.first, 0.064);
  EXPECT_LT(r.fine.second, 0.178);
  EXPECT_GT(std::log2(r.coarse.first / r.fine.first), 3.0);
  EXPECT_GT(std::log2(r.coarse.second / r.fine.second), 1.1);
}
