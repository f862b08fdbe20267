// Transmitting (Lysmer-Kuhlemeyer) boundary of the SPH solver: reflection of
// plane P and S waves at normal incidence and of a cylindrical wave at
// oblique incidence, measured as the difference to the same run in a box
// three times as deep (identical until the bottom reflection returns).
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_solver.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace elastosph;

namespace
{
  // 2D box [-2, 2] x [-depth, 0], top free and loaded, the rest
  // transmitting (@p bottom = "": the bottom free, the positive control);
  // the receiver series (raw) of the top centre and x = 1.5. The time step
  // is fixed (below every box's bound), so that the runs of two depths are
  // sampled at the same times and their difference holds no time-step
  // difference.
  ReceiverSeries<2>
  run(const double       depth,
      const std::string &scheme,
      const std::string &load,
      const std::string &bottom = ", 2")
  {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("elastosph_tr_" + std::to_string(::getpid()));
    std::ostringstream text;
    text << "set Dimension = 2\n"
         << "subsection Geometry\n set Lower corner = -2, " << -depth
         << "\n set Upper corner = 2, 0\nend\n"
         << "subsection SPH\n set Scheme = " << scheme
         << "\n set Particle spacing = 0.1\n set Smoothing length = 0.1\n"
         << " set Filter coefficient = 0\n set Deconvolution = false\nend\n"
         << "subsection Boundary conditions\n set Transmitting = 0, 1" << bottom
         << "\nend\n"
         << load
         << "subsection Time\n set End time = 7\n set Time step = 0.04\nend\n"
         << "subsection Receivers\n set Points = 0, 0; 1.5, 0\n"
         << " set Interval = 0.01\nend\n"
         << "subsection Output\n set Directory = " << dir.string()
         << "\n set Energy interval = 0\n set Plot = false\nend\n";
    const Scene        scene = read_scene_from_string(text.str(), "tr.prm");
    const Domain<2>    domain(scene);
    SPHSolver<2>       solver(scene, domain);
    std::ostringstream log;
    solver.run(log);
    std::filesystem::remove_all(dir);
    return solver.traces(false);
  }

  // max |short - deep| of component c at receiver r over [t0, t1], relative
  // to the peak of the deep run.
  double
  reflection(const ReceiverSeries<2> &shallow,
             const ReceiverSeries<2> &deep,
             const unsigned int       r,
             const unsigned int       c,
             const double             t0,
             const double             t1)
  {
    const auto  a = shallow.velocity_trace(r, c);
    const auto  b = deep.velocity_trace(r, c);
    const auto &t = deep.times();
    EXPECT_EQ(shallow.times(), t); // the same samples
    EXPECT_GE(t.back(), t1);
    double diff = 0, peak = 0;
    for (unsigned int k = 0; k < t.size() && k < a.size(); ++k)
      {
        peak = std::max(peak, std::abs(b[k]));
        if (t[k] >= t0 && t[k] <= t1)
          diff = std::max(diff, std::abs(a[k] - b[k]));
      }
    return diff / peak;
  }

  const std::string c6 = "16384*(t/1)^7*(1-t/1)^7*(t<1)";
} // namespace

TEST(SPHTransmitting, PlaneWavesAtNormalIncidence)
{
  // Uniform pressure (P) or shear (S) traction over the whole top face with
  // a C6 pulse of duration 1: plane waves travel down; the bottom at depth
  // 3 sends a reflection back to the top at 2 * 3 / c.
  const std::string p_load =
    "subsection Surface load\n set Boundary id = 3\n set Center = 0, 0\n"
    " set Half width = 2\n set Time function = c6 bump\n"
    " set Pulse duration = 1\nend\n";
  const std::string s_load =
    "subsection Surface load\n set Boundary id = -1\n set Center = 0, 0\nend\n"
    "subsection Traction\n set Boundary ids = 3\n set Expression = " +
    c6 + "; 0\nend\n";
  for (const std::string scheme : {"consistent", "paper"})
    {
      const double cp = std::sqrt(3.0), cs = 1.0;
      const auto   p3 = run(3, scheme, p_load), p9 = run(9, scheme, p_load);
      const double rp = reflection(p3, p9, 0, 1, 6 / cp - 0.5, 6 / cp + 1.5);
      const auto   s3 = run(3, scheme, s_load), s9 = run(9, scheme, s_load);
      const double rs = reflection(s3, s9, 0, 0, 6 / cs - 0.5, 7.0);
      std::cout << "[measured] " << scheme
                << " scheme, spacing 0.1: normal-incidence reflection P " << rp
                << ", S " << rs << " (of the incident peak)\n";
      // Measured: paper P 0.135, S 0.026; consistent P 0.275, S 0.165 (its
      // boundary rows enforce the dashpot traction as a kernel-weighted
      // penalty, which reflects more; evaluating the dashpot at the patch,
      // T_p = -rho C v_b, made it worse: 0.35 / 0.25). Pinned with a margin
      // so it can only get better; FEM reaches 0.02 at h = 0.1.
      EXPECT_LT(rp, scheme == "paper" ? 0.15 : 0.30);
      EXPECT_LT(rs, scheme == "paper" ? 0.03 : 0.19);
      // The measure sees a reflection: a free bottom sends the plane P
      // wave back whole (reflection coefficient -1 of the stress, the
      // velocity doubled at the top on its return).
      const auto   free3 = run(3, scheme, p_load, "");
      const double rfree =
        reflection(free3, p9, 0, 1, 6 / cp - 0.5, 6 / cp + 1.5);
      std::cout << "[measured] " << scheme
                << " scheme, free bottom (positive control): " << rfree << "\n";
      EXPECT_GT(rfree, 0.8);
    }
}

TEST(SPHTransmitting, ObliqueIncidence)
{
  // A point force at the top centre: at the receiver x = 1.5 the P wave
  // reflected from the bottom (depth 3) arrives at about 14 degrees from
  // the normal, the one from the side face x = 2 at grazing angles.
  const std::string load =
    "subsection Surface load\n set Boundary id = 3\n set Center = 0, 0\n"
    " set Half width = 0\n set Time function = c6 bump\n"
    " set Pulse duration = 1\nend\n";
  for (const std::string scheme : {"consistent", "paper"})
    {
      const double cp = std::sqrt(3.0);
      const auto   a = run(3, scheme, load), b = run(9, scheme, load);
      const double t0 = std::sqrt(1.5 * 1.5 + 36.0) / cp - 0.5;
      const double r  = reflection(a, b, 1, 1, t0, t0 + 2.0);
      std::cout << "[measured] " << scheme
                << " scheme: oblique (bottom, ~14 deg) reflection at x = 1.5: "
                << r << " of the deep run's peak\n";
      // Measured: paper 0.035, consistent 0.094 (relative to the larger
      // direct peak, so not comparable to the plane-wave numbers; 0.024 /
      // 0.093 with each depth's own automatic step instead of the common
      // 0.04); pinned with a margin.
      EXPECT_LT(r, scheme == "paper" ? 0.04 : 0.10);
      // Positive control: with a free bottom the same measure reads the
      // whole reflection.
      const double rfree =
        reflection(run(3, scheme, load, ""), b, 1, 1, t0, t0 + 2.0);
      std::cout << "[measured] " << scheme
                << " scheme, free bottom (positive control): " << rfree << "\n";
      EXPECT_GT(rfree, 3 * r);
    }
}
