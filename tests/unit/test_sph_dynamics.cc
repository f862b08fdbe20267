// The paper's SPH scheme in time: energy of a free box (growing modes
// measured against the spectrum), the filter's effect, a transmitting box,
// the consistent scheme's spectrum, the automatic step against the load's
// pulse and prescribed motion (plane-wave reflection: test_sph_transmitting;
// the Lamb scene: test_sph_lamb).
#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/sph/sph_solver.h>

#include "sph_test_tools.h"
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

using namespace elastosph;

namespace
{
  // Largest growth rate of central differences for u'' = L u / rho
  // (rho = 1): per eigenvalue lambda the amplification factors z solve
  // z^2 - (2 + dt^2 lambda) z + 1 = 0; the rate is ln|z| / dt (dense).
  template <int dim>
  double
  spectral_growth_rate(const SPHSolver<dim> &solver)
  {
    const double       dt = solver.time_step();
    const auto        &M  = solver.spatial_operator().block_matrix();
    const unsigned int n  = M.n_rows() * dim;
    Eigen::MatrixXd    A  = Eigen::MatrixXd::Zero(n, n);
    for (unsigned int a = 0; a < M.n_rows(); ++a)
      for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            A(a * dim + i, M.col[k] * dim + j) = M.block(k)[i * dim + j];
    Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
    double                              rate = 0;
    for (int i = 0; i < es.eigenvalues().size(); ++i)
      {
        const std::complex<double> b = 2.0 + dt * dt * es.eigenvalues()(i);
        const std::complex<double> d = std::sqrt(b * b - 4.0);
        for (const auto z : {0.5 * (b + d), 0.5 * (b - d)})
          rate = std::max(rate, std::log(std::abs(z)) / dt);
      }
    return rate;
  }

  // Largest growth rate of the whole step, filter and dashpots included:
  // the step maps (u^n, v^{n-1/2}) linearly to (u^{n+1}, v^{n+1/2}) with
  // v^{n+1/2} = (u^{n+1} - u^n) / dt (leapfrog; the velocity filter acts
  // before u moves on), so its matrix is the image of the unit states
  // (dense); the rate is ln max|z| / dt over its eigenvalues z.
  template <int dim>
  double
  step_growth_rate(SPHSolver<dim> &solver)
  {
    const double        dt = solver.time_step();
    const unsigned int  N  = solver.discretization().n_particles() * dim;
    Eigen::MatrixXd     S(2 * N, 2 * N);
    std::vector<double> u(N), v(N);
    for (unsigned int j = 0; j < 2 * N; ++j)
      {
        std::fill(u.begin(), u.end(), 0.0);
        std::fill(v.begin(), v.end(), 0.0);
        (j < N ? u[j] : v[j - N]) = 1.0;
        solver.set_state(u, v);
        solver.advance(false);
        const auto &next = solver.displacement();
        for (unsigned int i = 0; i < N; ++i)
          {
            S(i, j)     = next[i];
            S(N + i, j) = (next[i] - u[i]) / dt;
          }
      }
    const Eigen::VectorXcd z =
      Eigen::EigenSolver<Eigen::MatrixXd>(S, false).eigenvalues();
    return std::log(z.cwiseAbs().maxCoeff()) / dt;
  }

  // Run from a random displacement; return the energy growth rate
  // d(ln E)/dt fitted over the second half of the run.
  template <int dim>
  double
  energy_growth(SPHSolver<dim> &solver, const unsigned int n_steps)
  {
    std::mt19937                           rng(7);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    std::vector<double> u0(solver.discretization().n_particles() * dim),
      v0(u0.size(), 0.0);
    for (auto &x : u0)
      x = u(rng);
    solver.set_state(u0, v0);
    std::vector<double> t, logE;
    for (unsigned int s = 0; s < n_steps; ++s)
      {
        solver.advance(true);
        const auto  &e = solver.energy();
        const double E = e.level_energy;
        if (!std::isfinite(E) || E > 1e30)
          break;
        t.push_back(e.time);
        logE.push_back(std::log(E));
      }
    // Least-squares slope over the second half.
    const unsigned int first = t.size() / 2;
    double             st = 0, sl = 0, stt = 0, stl = 0, m = t.size() - first;
    for (unsigned int i = first; i < t.size(); ++i)
      {
        st += t[i];
        sl += logE[i];
        stt += t[i] * t[i];
        stl += t[i] * logE[i];
      }
    return (m * stl - st * sl) / (m * stt - st * st);
  }
} // namespace

TEST(SPHDynamics, FreeBoxEnergyGrowsAtTheSpectralRate)
{
  // 5^3 free box, paper's operator, no filter: the energy grows like
  // exp(2 gamma t) with gamma the largest discrete growth rate predicted
  // from the operator's eigenvalues (an independent computation).
  const Scene scene =
    elastosph_test::free_box(3, 4, " set Filter coefficient = 0\n");
  const Domain<3> domain(scene);
  SPHSolver<3>    solver(scene, domain);
  const double    gamma = spectral_growth_rate(solver);
  const double    rate  = energy_growth(solver, 10000);
  std::cout << "[measured] free 5^3 box, no filter: energy growth rate " << rate
            << " per unit time, 2 x spectral growth rate " << 2 * gamma
            << ", dt " << solver.time_step() << "\n";
  EXPECT_NEAR(rate, 2 * gamma, 0.05 * 2 * gamma);
}

TEST(SPHDynamics, FilterSlowsTheGrowth)
{
  // The paper's filter 0.1 on the velocity: the energy grows at twice the
  // growth rate of the filtered step's matrix (an independent computation
  // from the step itself), slower than without the filter.
  const Scene     scene = elastosph_test::free_box(3, 4);
  const Domain<3> domain(scene);
  SPHSolver<3>    solver(scene, domain);
  const double    gamma = step_growth_rate(solver);
  const double    rate  = energy_growth(solver, 10000);
  std::cout << "[measured] free 5^3 box, filter 0.1: energy growth rate "
            << rate << " per unit time, 2 x the step's growth rate "
            << 2 * gamma << "\n";
  EXPECT_NEAR(rate, 2 * gamma, 0.05 * 2 * gamma);
  const Scene plain =
    elastosph_test::free_box(3, 4, " set Filter coefficient = 0\n");
  const Domain<3> plain_domain(plain);
  SPHSolver<3>    unfiltered(plain, plain_domain);
  // Without the filter the step's rate is the operator's spectral one.
  EXPECT_NEAR(step_growth_rate(unfiltered),
              spectral_growth_rate(unfiltered),
              1e-8 * spectral_growth_rate(unfiltered));
  EXPECT_LT(rate, 0.9 * energy_growth(unfiltered, 10000));
}

TEST(SPHDynamics, DisplacementFilter)
{
  // Filter field = displacement smooths u after each step, u' = F(u + dt
  // v'), instead of v, u' = u + dt F(v'); F is linear, so from one state the
  // two differ by F(u) - u = alpha (M u - u), M the Shepard mean over the
  // neighbours b != a with weights W_ab V_b (eq. 33), computed here by
  // brute force over all pairs.
  const Scene velocity_scene = elastosph_test::free_box(3, 4);
  const Scene displacement_scene =
    elastosph_test::free_box(3, 4, " set Filter field = displacement\n");
  const Domain<3>                        domain(velocity_scene);
  SPHSolver<3>                           on_v(velocity_scene, domain);
  SPHSolver<3>                           on_u(displacement_scene, domain);
  const auto                            &disc = on_u.discretization();
  const unsigned                         n    = disc.n_particles();
  std::mt19937                           random(5);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::vector<double>                    u(3 * n), v(3 * n);
  for (auto &x : u)
    x = uniform(random);
  for (auto &x : v)
    x = uniform(random);
  on_v.set_state(u, v);
  on_u.set_state(u, v);
  on_v.advance(false);
  on_u.advance(false);
  const auto  &x     = disc.particles().position;
  const double alpha = displacement_scene.sph.filter_coefficient;
  double       worst = 0, size = 0;
  for (unsigned int a = 0; a < n; ++a)
    {
      double mean[3] = {}, weight = 0;
      for (unsigned int b = 0; b < n; ++b)
        if (b != a)
          {
            const double w =
              disc.kernel().value(x[a].distance(x[b])) * disc.volume()[b];
            weight += w;
            for (unsigned int d = 0; d < 3; ++d)
              mean[d] += w * u[3 * b + d];
          }
      for (unsigned int d = 0; d < 3; ++d)
        {
          const double expected = alpha * (mean[d] / weight - u[3 * a + d]);
          const double got =
            on_u.displacement()[3 * a + d] - on_v.displacement()[3 * a + d];
          worst = std::max(worst, std::abs(got - expected));
          size  = std::max(size, std::abs(expected));
        }
    }
  std::cout << "[measured] displacement against velocity filter, one step: "
            << "largest deviation from alpha (M u - u) " << worst << " (size "
            << size << ")\n";
  EXPECT_GT(size, 0.01);
  EXPECT_LT(worst, 1e-12 * size);

  // It damps the growth of the free box too (measured 1.093 without a
  // filter, 0.840 with either field).
  const auto rate = [](const std::string &lines) {
    const Scene     scene = elastosph_test::free_box(3, 4, lines);
    const Domain<3> domain(scene);
    SPHSolver<3>    solver(scene, domain);
    return energy_growth(solver, 10000);
  };
  const double unfiltered   = rate(" set Filter coefficient = 0\n");
  const double displacement = rate(" set Filter field = displacement\n");
  std::cout << "[measured] free 5^3 box, energy growth rate: no filter "
            << unfiltered << ", filter 0.1 on u " << displacement
            << " per unit time\n";
  EXPECT_LT(displacement, 0.9 * unfiltered);
}

TEST(SPHDynamics, TransmittingBoxWithFilterDecays)
{
  // All faces transmitting, paper's filter: the energy of a random initial
  // state leaves the box.
  const Scene scene           = elastosph_test::free_box(3, 6);
  Scene       s               = scene;
  s.boundary.transmitting_ids = {0, 1, 2, 3, 4, 5};
  const Domain<3> domain(s);
  SPHSolver<3>    solver(s, domain);
  const double    rate = energy_growth(solver, 400);
  std::cout << "[measured] transmitting 7^3 box, filter 0.1: energy rate "
            << rate << " per unit time\n";
  EXPECT_LT(rate, 0.0);
  // Is it the dashpots? Without the filter, the 5^3 box's step (dashpots
  // included) has no growing mode either, and the energy follows its
  // slowest decay.
  Scene small = elastosph_test::free_box(3, 4, " set Filter coefficient = 0\n");
  small.boundary.transmitting_ids = {0, 1, 2, 3, 4, 5};
  const Domain<3> small_domain(small);
  SPHSolver<3>    unfiltered(small, small_domain);
  const double    gamma = step_growth_rate(unfiltered);
  const double    decay = energy_growth(unfiltered, 2000);
  std::cout << "[measured] transmitting 5^3 box, no filter: step growth rate "
            << gamma << ", energy rate " << decay << "\n";
  EXPECT_LT(gamma, 0.0);
  EXPECT_NEAR(decay, 2 * gamma, 0.1 * std::abs(2 * gamma));
}

TEST(SPHDynamics, ConsistentSchemeSpectrum)
{
  // The consistent scheme's free 3D boxes grow (its boundary rows are not
  // symmetric: the static edge and corner modes of doc/stability.md). The
  // growth rate of the step's spectrum is what the stepping itself shows:
  // the energy of a random state grows at twice it (measured 0.66 and 0.64
  // per unit time on the 5^3 and 7^3 boxes).
  for (const unsigned int cells : {4u, 6u})
    {
      const Scene scene =
        elastosph_test::free_box(3, cells, " set Scheme = consistent\n");
      const Domain<3> domain(scene);
      SPHSolver<3>    solver(scene, domain);
      const double    gamma = spectral_growth_rate(solver);
      // 400 steps: the fastest mode dominates the second half, and the
      // energy (about e^{2 gamma t}, t about 220) stays finite.
      const double rate = energy_growth(solver, 400);
      std::cout << "[measured] consistent scheme, free " << cells + 1
                << "^3 box: largest discrete growth rate " << gamma
                << " per unit time (dt " << solver.time_step()
                << "), energy growth rate " << rate << "\n";
      EXPECT_GT(gamma, 0.1);
      EXPECT_NEAR(rate, 2 * gamma, 0.05 * 2 * gamma);
    }
}

TEST(SPHDynamics, AutomaticStepSamplesTheLoadPulse)
{
  // With a surface load the automatic step is at most a quarter of the
  // Pulse duration (fourth-order integrator: a sixteenth, and a 32nd for
  // the triangle, whose kinks excite the fastest modes), however large the
  // stability bound: a short pulse is never stepped over. The paper's box
  // at spacing 0.5 has a bound of about 0.3.
  struct Case
  {
    std::string integrator, time_function;
    double      cap;
  };
  for (const Case &c : {Case{"leapfrog", "triangle", 0.05},
                        Case{"fourth order", "triangle", 0.00625},
                        Case{"fourth order", "c6 bump", 0.0125}})
    {
      const Scene scene = read_scene_from_string(
        "subsection Geometry\n set Lower corner = -4, -4, -4\n"
        " set Upper corner = 4, 4, 0\nend\n"
        "subsection Surface load\n set Pulse duration = 0.2\n"
        " set Time function = " +
          c.time_function +
          "\nend\n"
          "subsection Receivers\n set Points = 1, 0, 0\nend\n"
          "subsection SPH\n set Particle spacing = 0.5\n"
          " set Summation by parts order = 4\nend\n"
          "subsection Time\n set End time = 1\n set Integrator = " +
          c.integrator + "\nend\n",
        "pulse.prm");
      const Domain<3>    domain(scene);
      const SPHSolver<3> solver(scene, domain);
      std::cout << "[measured] " << c.integrator << ", " << c.time_function
                << ": bound " << solver.time_step_bound() << ", dt "
                << solver.time_step() << " (cap " << c.cap << ")\n";
      EXPECT_GT(0.9 * solver.time_step_bound(), c.cap);
      EXPECT_LE(solver.time_step(), c.cap * (1 + 1e-12));
      EXPECT_GT(solver.time_step(), 0.9 * c.cap);
      EXPECT_NE(solver.time_step_note().find(
                  "at most Pulse duration / " +
                  std::to_string(std::lround(0.2 / c.cap))),
                std::string::npos)
        << solver.time_step_note();
    }
}

TEST(SPHDynamics, PrescribedMotionDefinedFromTimeZeroOnly)
{
  // Fixed displacement g = 0.01 sqrt(t): g(-dt) does not exist, so the
  // start (and the fourth-order integrator's g_tt at t = 0) continues g
  // linearly before 0; the face must follow g exactly, with leapfrog (weak
  // form) and with the fourth-order integrator (summation by parts, auto).
  // g = 1 / (t + y - 1) is not finite at the fixed particle (0, 1) at
  // t = 0 (finite at the origin, where the scene parser evaluates it for
  // syntax): the solver refuses it naming the entry.
  const auto scene = [](const std::string &g, const std::string &scheme) {
    return read_scene_from_string(
      "set Dimension = 2\nsubsection Geometry\n set Lower corner = 0, 0\n"
      " set Upper corner = 2, 2\nend\n"
      "subsection Boundary conditions\n set Fixed = 0\n"
      " set Fixed displacement = " +
        g +
        "; 0\n set Free = 1, 2, 3\n set Transmitting =\nend\n"
        "subsection Surface load\n set Boundary id = -1\nend\n"
        "subsection Receivers\n set Points =\nend\n"
        "subsection SPH\n set Scheme = " +
        scheme +
        "\n set Summation by parts order = 4\n set Particle spacing = "
        "0.25\n set Smoothing length = 0.25\nend\n"
        "subsection Time\n set End time = 1\nend\n",
      "sqrt.prm");
  };
  for (const std::string scheme : {"weak form", "summation by parts"})
    {
      const Scene     s = scene("0.01 * sqrt(t)", scheme);
      const Domain<2> domain(s);
      SPHSolver<2>    solver(s, domain);
      const auto     &x     = solver.discretization().particles().position;
      double          worst = 0, scale = 0;
      for (unsigned int k = 0; k < 20; ++k)
        {
          solver.advance(false);
          const double g = 0.01 * std::sqrt(solver.current_time());
          for (unsigned int a = 0; a < solver.discretization().n_particles();
               ++a)
            if (x[a][0] < 1e-12)
              worst =
                std::max(worst, std::abs(solver.displacement()[2 * a] - g));
          scale = g;
        }
      std::cout << "[measured] sqrt(t) on the fixed face, " << scheme
                << ": largest deviation " << worst << " (g = " << scale
                << " at the end)\n";
      EXPECT_GT(scale, 1e-3);
      EXPECT_LT(worst, 1e-15);
      for (const auto &v : solver.displacement())
        EXPECT_TRUE(std::isfinite(v)) << scheme;
      for (const auto &v : solver.velocity())
        EXPECT_TRUE(std::isfinite(v)) << scheme;
    }

  const Scene bad = scene("0.01 / (t + y - 1)", "weak form");
  try
    {
      const Domain<2>    d(bad);
      const SPHSolver<2> never(bad, d);
      FAIL() << "1 / (t + y - 1) was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("Fixed displacement"),
                std::string::npos)
        << e.what();
      EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos);
    }
}
