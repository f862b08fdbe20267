// The default scheme (Scheme = summation by parts): the 1D operator's
// defining properties, the quadratic patch test at every particle, symmetry
// and semidefiniteness in the norm, no growing mode in free and Lamb boxes,
// bounded energy over 10^5 steps, and bad input.
#include <elastosph/analysis/stability_analyzer.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/boundary/surface_load.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/scene/simulation.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/sph_solver.h>
#include <elastosph/time/stable_time_step.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <tuple>
#ifdef _OPENMP
#  include <omp.h>
#endif

#include "sph_test_tools.h"

using namespace elastosph;

namespace
{
  using elastosph_test::OperatorSetup;

  const std::string sbp = " set Scheme = summation by parts\n";

  // The SPH lines of the scheme at @p order and the smallest box side (in
  // spacings) that order allows plus one.
  std::string
  sbp_order(const unsigned int order)
  {
    return sbp + " set Summation by parts order = " + std::to_string(order) +
           "\n";
  }
  unsigned int
  box_cells(const unsigned int order)
  {
    return SBPDerivative::minimum_spacings(order) + 1;
  }

  // The operators the 2D/3D tests below check: order 4, order 6 with the
  // default (optimised) closure and with the highest-order closure.
  struct Variant
  {
    unsigned int order;
    std::string  name, prm;
  };
  const std::array<Variant, 3> variants{
    {{4, "order 4", sbp_order(4)},
     {6, "order 6", sbp_order(6)},
     {6,
      "order 6 highest-order closure",
      sbp_order(6) + " set Summation by parts closure = highest order\n"}}};

  // Dense D of the 1D operator.
  std::vector<std::vector<double>>
  dense(const SBPDerivative &D)
  {
    const unsigned int               N = D.n_points();
    std::vector<std::vector<double>> M(N, std::vector<double>(N, 0.0));
    for (unsigned int i = 0; i < N; ++i)
      for (unsigned int k = 0; k < D.derivative.width(i); ++k)
        M[i][D.derivative.first(i) + k] = D.derivative.values(i)[k];
    return M;
  }
} // namespace

TEST(SummationByParts, OneDimensionalOperatorProperties)
{
  // Order q = 4 and 6 (closures of m = q rows) with boundary accuracy tau
  // (4: 2; 6: 3 for the highest-order closure, 2 for the optimised one):
  // exact for degree tau in every row and degree q in the interior rows,
  // H D + (H D)^T = B, the norm positive and exact for degree 2 tau - 1,
  // the narrow correction makes the interior the compact second difference
  // of order q; also with different closures at the two ends (the
  // optimised one at a free face, the highest-order one at a transmitting
  // face).
  constexpr auto highest_order = SBPClosure::highest_order;
  constexpr auto optimised     = SBPClosure::optimised;
  const std::array<std::tuple<unsigned int, SBPClosure, SBPClosure, unsigned>,
                   4>
    closures{{{4, optimised, optimised, 2},
              {6, highest_order, highest_order, 3},
              {6, optimised, optimised, 2},
              {6, optimised, highest_order, 2}}};
  for (const auto &[order, lower, upper, tau] : closures)
    {
      const unsigned int least = SBPDerivative::minimum_spacings(order);
      for (const unsigned int n : {least, least + 5, 40u})
        {
          const double        s = 0.25;
          const SBPDerivative D(n, s, order, {{lower, upper}});
          const auto          M = dense(D);
          const unsigned int  N = n + 1, m = order;
          double              worst_boundary = 0, worst_interior = 0;
          for (unsigned int p = 0; p <= order; ++p)
            for (unsigned int i = 0; i < N; ++i)
              {
                double sum = 0;
                for (unsigned int j = 0; j < N; ++j)
                  sum += M[i][j] * std::pow(j * s, p);
                const double exact = p == 0 ? 0.0 : p * std::pow(i * s, p - 1);
                const double err   = std::abs(sum - exact) / std::pow(n * s, p);
                if (i >= m && i + m <= n)
                  worst_interior = std::max(worst_interior, err);
                else if (p <= tau)
                  worst_boundary = std::max(worst_boundary, err);
              }
          EXPECT_LT(worst_boundary, 1e-12) << order << " " << n;
          EXPECT_LT(worst_interior, 1e-12) << order << " " << n;
          // Summation by parts: H D + (H D)^T = diag(-1, 0, ..., 0, 1).
          double worst_sbp = 0;
          for (unsigned int i = 0; i < N; ++i)
            for (unsigned int j = 0; j < N; ++j)
              {
                const double B = (i == j) * ((i == n) - (i == 0.0));
                worst_sbp      = std::max(worst_sbp,
                                     std::abs(D.weight(i) * M[i][j] +
                                              D.weight(j) * M[j][i] - B));
              }
          EXPECT_LT(worst_sbp, 1e-13) << order << " " << n;
          // The norm is positive and integrates degree 2 tau - 1 exactly;
          // the transposed rows match.
          for (unsigned int i = 0; i < N; ++i)
            EXPECT_GT(D.weight(i), 0.2 * s);
          for (unsigned int p = 0; p < 2 * tau; ++p)
            {
              double sum = 0;
              for (unsigned int i = 0; i < N; ++i)
                sum += D.weight(i) * std::pow(i * s, p);
              EXPECT_NEAR(sum,
                          std::pow(n * s, p + 1) / (p + 1),
                          1e-12 * std::pow(n * s, p + 1));
            }
          const auto &Dt = D.derivative_transposed;
          for (unsigned int j = 0; j < N; ++j)
            for (unsigned int k = 0; k < Dt.width(j); ++k)
              EXPECT_EQ(Dt.values(j)[k], M[Dt.first(j) + k][j]);
          // Narrow-stencil correction G: zero on degree q / 2 at every
          // point, W G symmetric and positive semidefinite, and in the
          // interior D^T W D / W + G is the compact second difference of
          // order q, with the sign of -d^2/dx^2:
          //   q = 4: (-1, 16, -30, 16, -1) / (12 s^2),
          //   q = 6: (2, -27, 270, -490, 270, -27, 2) / (180 s^2).
          const auto                      &G = D.narrow_correction;
          std::vector<std::vector<double>> WG(N, std::vector<double>(N, 0.0));
          for (unsigned int i = 0; i < N; ++i)
            for (unsigned int k = 0; k < G.width(i); ++k)
              WG[i][G.first(i) + k] = D.weight(i) * G.values(i)[k];
          for (unsigned int i = 0; i < N; ++i)
            {
              for (unsigned int p = 0; p <= order / 2; ++p)
                {
                  double sum = 0;
                  for (unsigned int j = 0; j < N; ++j)
                    sum += WG[i][j] * std::pow(j * s, p);
                  EXPECT_NEAR(sum, 0.0, 1e-10 * std::pow(n * s, p)) << i;
                }
              for (unsigned int j = 0; j < N; ++j)
                EXPECT_NEAR(WG[i][j], WG[j][i], 1e-13);
            }
          std::mt19937                           rng(n);
          std::uniform_real_distribution<double> dist(-1, 1);
          for (unsigned int trial = 0; trial < 20; ++trial)
            {
              std::vector<double> v(N);
              for (auto &e : v)
                e = dist(rng);
              double energy = 0;
              for (unsigned int i = 0; i < N; ++i)
                for (unsigned int j = 0; j < N; ++j)
                  energy += v[i] * WG[i][j] * v[j];
              EXPECT_GE(energy, -1e-12);
            }
          const std::vector<double> compact =
            order == 4 ? std::vector<double>{1. / 12,
                                             -16. / 12,
                                             30. / 12,
                                             -16. / 12,
                                             1. / 12}
                       : std::vector<double>{-2. / 180,
                                             27. / 180,
                                             -270. / 180,
                                             490. / 180,
                                             -270. / 180,
                                             27. / 180,
                                             -2. / 180};
          const unsigned int half = order / 2, inner = m + half;
          for (unsigned int i = inner; i + inner <= n; ++i)
            for (unsigned int j = 0; j < N; ++j)
              {
                double wide = 0; // (D^T W D)_ij / W_ii
                for (unsigned int r = 0; r < N; ++r)
                  wide += M[r][i] * D.weight(r) * M[r][j];
                const double expected = (j + half >= i && j <= i + half)
                                          ? compact[j + half - i] / (s * s)
                                          : 0.0;
                EXPECT_NEAR((wide + WG[i][j]) / D.weight(i), expected, 1e-10)
                  << order << ": " << i << " " << j;
              }
        }
      EXPECT_THROW(SBPDerivative(least - 1, 1.0, order), std::invalid_argument);
    }
  EXPECT_THROW(SBPDerivative(40, 1.0, 5), std::invalid_argument);
}

TEST(SummationByParts, QuadraticPatchTestAtEveryParticle)
{
  // (L u)_a = div sigma(u) - (A_a / V_a) sigma(u)(x_a) n_a for every
  // quadratic u, boundary, edge and corner particles included: a quadratic
  // field with its own body force and nodal traction stays at rest.
  for (const auto &[order, name, prm] : variants)
    for (const unsigned int dim : {2u, 3u})
      {
        Scene scene = elastosph_test::free_box(dim, box_cells(order), prm, 0.5);
        // lambda != mu, rho != 1: every elastic term keeps its own factor.
        scene.material.density     = 2.3;
        scene.material.lame_lambda = 1.9;
        scene.material.lame_mu     = 0.7;
        const double lambda        = scene.material.lame_lambda,
                     mu            = scene.material.lame_mu;
        const auto run             = [&](auto dim_tag) {
          constexpr int                           d = decltype(dim_tag)::value;
          const OperatorSetup<d>                  s(scene);
          const elastosph_test::QuadraticField<d> field;
          const auto                             &disc = *s.disc;
          const auto                             &x = disc.particles().position;
          const unsigned                          n = disc.n_particles();
          const auto Lu = s.apply([&](const dealii::Point<d> &p, unsigned i) {
            return field.value(p, i);
          });
          const dealii::Tensor<1, d> div_sigma = field.div_sigma(lambda, mu);
          double                     worst     = 0;
          for (unsigned int a = 0; a < n; ++a)
            {
              const dealii::Tensor<2, d> G = field.gradient(x[a]);
              dealii::Tensor<1, d>       r;
              for (int i = 0; i < d; ++i)
                r[i] = Lu[a * d + i];
              for (unsigned int p = disc.particles().patch_start[a];
                   p < disc.particles().patch_start[a + 1];
                   ++p)
                {
                  r += disc.patch_area()[p] / disc.volume()[a] *
                       elastosph_test::hooke_traction(G,
                                                      disc.patch_normal(p),
                                                      lambda,
                                                      mu);
                }
              worst = std::max(worst, (r - div_sigma).norm());
            }
          std::cout << "[measured] summation by parts " << name << ", " << d
                    << "D: largest quadratic patch-test residual " << worst
                    << " (|div sigma| " << div_sigma.norm() << ")\n";
          EXPECT_LT(worst, 1e-10 * div_sigma.norm());
        };
        if (dim == 2)
          run(std::integral_constant<int, 2>());
        else
          run(std::integral_constant<int, 3>());
      }
}

TEST(SummationByParts, SymmetricSemidefiniteWithRigidNullSpace)
{
  // v . V L u = u . V L v, u . V L u <= 0 for random fields, and L kills
  // the rigid motions; every variant.
  for (const auto &[order, name, prm] : variants)
    {
      const Scene scene =
        elastosph_test::free_box(3, box_cells(order), prm, 0.5);
      const OperatorSetup<3>                 s(scene);
      const auto                            &V = s.disc->volume();
      const auto                            &x = s.disc->particles().position;
      const unsigned                         n = s.disc->n_particles();
      std::mt19937                           rng(7);
      std::uniform_real_distribution<double> dist(-1, 1);
      std::vector<double> u(3 * n), v(3 * n), Lu(3 * n), Lv(3 * n);
      for (auto &e : u)
        e = dist(rng);
      for (auto &e : v)
        e = dist(rng);
      s.op->vmult(Lu, u);
      s.op->vmult(Lv, v);
      double vLu = 0, uLv = 0, uLu = 0, scale = 0;
      for (unsigned int k = 0; k < 3 * n; ++k)
        {
          vLu += V[k / 3] * v[k] * Lu[k];
          uLv += V[k / 3] * u[k] * Lv[k];
          uLu += V[k / 3] * u[k] * Lu[k];
          scale += V[k / 3] * std::abs(u[k] * Lu[k]);
        }
      EXPECT_LT(std::abs(vLu - uLv), 1e-12 * scale);
      EXPECT_LT(uLu, 0.0);
      // Rotation about the z axis plus a translation.
      for (unsigned int a = 0; a < n; ++a)
        {
          u[3 * a]     = 0.3 - x[a][1];
          u[3 * a + 1] = x[a][0];
          u[3 * a + 2] = 0.2;
        }
      s.op->vmult(Lu, u);
      double worst = 0;
      for (const double e : Lu)
        worst = std::max(worst, std::abs(e));
      EXPECT_LT(worst, 1e-11) << name;
    }
}

namespace
{
  // The analyser's small-box spectra (rows sph_box_free, sph_box_scene of
  // analysis/stability.csv) for the default settings, no filter: the
  // volume-scaled operator is symmetric (to 1e-12, so its spectrum is
  // real), no eigenvalue is positive (no growing mode; with the scene's
  // dashpots, which are semidefinite, the energy then cannot grow either);
  // the free box's zero modes are exactly the rigid motions (no hourglass
  // mode).
  template <int dim>
  void
  check_boxes(const Scene &scene)
  {
    StabilityOptions options;
    options.box_particles = 9;
    for (const bool with_scene : {false, true})
      {
        const Scene box      = small_box_scene(scene, 9, with_scene);
        const auto  spectrum = box_spectrum<dim>(box, "sph", options);
        std::cout << "[measured] summation by parts order "
                  << scene.sph.sbp_order << ", " << dim << "D box ("
                  << spectrum.n_dofs << " unknowns), "
                  << (with_scene ? "scene boundaries" : "free")
                  << ": growing modes " << spectrum.row.growing_modes
                  << ", largest growth rate " << spectrum.row.max_growth_rate
                  << ", near-zero " << spectrum.n_near_zero << ", complex "
                  << spectrum.n_complex << "\n";
        EXPECT_TRUE(spectrum.symmetric);
        EXPECT_EQ(spectrum.row.growing_modes, 0u);
        if (!with_scene)
          {
            EXPECT_EQ(spectrum.n_near_zero, dim == 2 ? 3u : 6u);
          }
      }
  }
} // namespace

TEST(SummationByParts, NoGrowingMode2DFreeAndLambBoxes)
{
  for (const auto &variant : variants)
    {
      Scene scene = elastosph_test::free_box(2, 9, variant.prm, 0.5);
      scene.boundary.free_ids         = {3};
      scene.boundary.transmitting_ids = {0, 1, 2};
      check_boxes<2>(scene);
    }
}

// 3D: 9^3 (order 4) and 15^3 (order 6) boxes, dense symmetric eigenproblems
// of 2187 and 10125 unknowns (6 minutes on 2 cores), so not in CI; run with
// --gtest_filter='StabilitySlow*'.
TEST(StabilitySlow, SummationByPartsNoGrowingMode3DBoxes)
{
  for (const unsigned int order : {4u, 6u})
    check_boxes<3>(elastosph_test::paper_scene(
      "subsection SPH\n set Scheme = summation by parts\n set Summation by "
      "parts order = " +
      std::to_string(order) + "\nend\n"));
}

// The CI check of the 3D boxes' semidefiniteness (the dense one above is in
// the slow suite): Lanczos for the top of the spectrum of L / rho, which is
// self-adjoint in the volumes. Its largest Ritz value never exceeds the
// largest eigenvalue and, from a generic start, converges to it from below:
// it must come to 0 (the rigid modes) and no higher. The control shifts the
// operator by +c: the same iteration then finds c, so a positive eigenvalue
// of that size would not be missed.
TEST(SummationByParts, NoPositiveEigenvalue3DBoxesByLanczos)
{
  for (const unsigned int order : {4u, 6u})
    for (const bool with_scene : {false, true})
      {
        const Scene scene = elastosph_test::paper_scene(
          "subsection SPH\n set Scheme = summation by parts\n set Summation "
          "by parts order = " +
          std::to_string(order) + "\nend\n");
        const Scene box = small_box_scene(scene, 9, with_scene);
        const elastosph_test::OperatorSetup<3> s(box);
        ASSERT_TRUE(s.op->volume_symmetric());
        const auto         &V   = s.disc->volume();
        const double        rho = box.material.density;
        const unsigned int  n   = 3 * s.disc->n_particles();
        std::vector<double> weights(n);
        for (unsigned int k = 0; k < n; ++k)
          weights[k] = V[k / 3];
        const double lambda_max =
          stable_step_eigenvalue(*s.op, V, rho).value; // of -L / rho
        const auto top = [&](const double shift) {
          return largest_eigenvalue_symmetric(
                   [&](std::vector<double>       &dst,
                       const std::vector<double> &src) {
                     s.op->vmult(dst, src);
                     for (unsigned int k = 0; k < n; ++k)
                       dst[k] = dst[k] / rho + shift * src[k];
                   },
                   weights,
                   0.0,
                   300)
            .ritz;
        };
        const double c     = 1e-3 * lambda_max;
        const double plain = top(0), shifted = top(c);
        std::cout << "[measured] order " << order << ", "
                  << (with_scene ? "Lamb" : "free") << " box of " << n / 3
                  << " particles: top of L / rho " << plain
                  << " (lambda_max of -L / rho " << lambda_max
                  << "), shifted by " << c << ": " << shifted << "\n";
        EXPECT_LT(plain, 1e-9 * lambda_max);
        EXPECT_NEAR(shifted, c, 0.01 * c);
      }
}

TEST(SummationByParts, FreeBoxStaysBoundedOver100000Steps)
{
  // The real stepping (SPHSolver::advance) of an undamped 2D free box (15 x
  // 15 particles, the default order 6) from a random displacement at 0.95 of
  // the solver's time-step bound: a symmetric semidefinite operator has no
  // growing mode, so the displacement norm stays bounded (the scheme's
  // automatic integrator, fourth order, conserves a modified energy as
  // leapfrog does).
  const Scene free = elastosph_test::free_box(2, 8, sbp, 0.5);
  const Scene box  = small_box_scene(free, 9, false);
#ifdef _OPENMP
  // 225 particles: threads would only add barrier waits.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  const auto run = box_run<2>(box, "free", 0.95, 100000);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  std::cout << "[measured] 10^5 steps at 0.95 dt_max: norm ratio "
            << run.amplification << ", growth rate " << run.growth_rate << "\n";
  EXPECT_EQ(run.steps, 100000u);
  EXPECT_TRUE(run.stable);
  EXPECT_LT(run.amplification, 3.0);
  EXPECT_LT(run.growth_rate, 1e-4);
}

TEST(SummationByParts, FreeBoxKeepsItsDiscreteEnergyOver100000Steps)
{
  // The same box and start, the energy the solver reports: with no load and
  // no dashpot the step's invariant (kinetic + strain of energy.csv,
  // doc/theory.md section 6) must stay at its initial value over 10^5 steps
  // to round-off (measured 8.9e-15 of it), and the energy at t_n, which the
  // step does not conserve, within a bounded factor of it: the random start
  // has content at the top of the spectrum, where at 0.95 of the bound the
  // modified stiffness is 1 - dt^2 omega^2 / 12 = 0.10 of the plain one, so
  // the two differ by up to 10x there (measured 2.4-9.6 times E(0)).
  const Scene free  = elastosph_test::free_box(2, 8, sbp, 0.5);
  Scene       box   = small_box_scene(free, 9, false);
  box.time.end_time = 1;
  const Domain<2> domain(box);
  {
    const SPHSolver<2> probe(box, domain);
    box.time.time_step = 0.95 * probe.time_step_bound();
  }
  box.time.force_time_step = true;
  box.time.end_time        = 1e5 * box.time.time_step;
  SPHSolver<2> solver(box, domain);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  std::mt19937                     rng(20260602);
  std::normal_distribution<double> g;
  std::vector<double> u0(solver.discretization().n_particles() * 2), v0;
  for (auto &x : u0)
    x = g(rng);
  v0.assign(u0.size(), 0.0);
  solver.set_state(u0, v0);
  double e0 = 0, drift = 0, level_min = 1e300, level_max = 0;
  for (unsigned int s = 0; s < 100000; ++s)
    {
      const bool check = s % 1000 == 0 || s == 99999;
      solver.advance(check);
      if (!check)
        continue;
      const auto  &e = solver.energy();
      const double E = e.kinetic + e.strain;
      if (s == 0)
        e0 = E;
      drift     = std::max(drift, std::abs(E - e0));
      level_min = std::min(level_min, e.level_energy);
      level_max = std::max(level_max, e.level_energy);
      EXPECT_EQ(e.load_work, 0.0);
      EXPECT_EQ(e.absorbed, 0.0);
    }
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  std::cout << "[measured] free 15^2 box, 10^5 steps at 0.95 dt_max: "
               "invariant drift "
            << drift / e0 << " of E(0) " << e0 << ", energy at t_n "
            << level_min / e0 << " to " << level_max / e0 << " of it\n";
  EXPECT_GT(e0, 0.0);
  EXPECT_LT(drift, 1e-10 * e0);
  EXPECT_GT(level_min, 1.0 * e0);
  EXPECT_LT(level_max, 15.0 * e0);
}

namespace
{
  // The nodal loads F_a of the scene @p text's surface load at t = 1 (the
  // triangle pulse's peak), handed to @p check with the discretisation.
  template <typename Check>
  void
  with_nodal_load(const std::string &text, const Check &check)
  {
    const Scene                scene = read_scene_from_string(text, "load.prm");
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const SurfaceLoad<3>       load(scene, disc);
    std::vector<double>        force(3 * disc.n_particles(), 0.0);
    load.add_to(1.0, force);
    check(disc, force);
  }
} // namespace

TEST(SummationByParts, SquareLoadHasExactMomentsToDegreeFive)
{
  // The nodal loads V_a F_a of a square traction whose edges fall off the
  // lattice reproduce its moments int x^i y^j dA, i, j <= 5, to round-off
  // (quintic interpolation quadrature); the overlap rule of the other
  // schemes only up to degree 1.
  const std::string text =
    "set Dimension = 3\n"
    "subsection Geometry\n set Lower corner = -2, -2, -4\n"
    " set Upper corner = 2, 2, 0\nend\n"
    "subsection SPH\n set Particle spacing = 0.25\nend\n"
    "subsection Surface load\n set Boundary id = 5\n"
    " set Center = 0.13, -0.21, 0\n set Half width = 0.61\n"
    " set Time function = triangle\nend\n"
    "subsection Receivers\n set Points =\nend\n";
  with_nodal_load(text, [](const auto &disc, const auto &force) {
    const unsigned int n = disc.n_particles();
    const auto        &x = disc.particles().position;
    const double lo_x = 0.13 - 0.61, hi_x = 0.13 + 0.61, lo_y = -0.21 - 0.61,
                 hi_y = -0.21 + 0.61;
    double worst      = 0;
    for (unsigned int i = 0; i <= 5; ++i)
      for (unsigned int j = 0; j <= 5; ++j)
        {
          double sum = 0;
          for (unsigned int a = 0; a < n; ++a)
            sum += disc.volume()[a] * force[3 * a + 2] * std::pow(x[a][0], i) *
                   std::pow(x[a][1], j);
          const double exact =
            -(std::pow(hi_x, i + 1) - std::pow(lo_x, i + 1)) / (i + 1) *
            (std::pow(hi_y, j + 1) - std::pow(lo_y, j + 1)) / (j + 1);
          worst = std::max(worst, std::abs(sum - exact));
        }
    std::cout << "[measured] square load moments to degree 5: largest error "
              << worst << "\n";
    EXPECT_LT(worst, 1e-13);
  });
}

TEST(SummationByParts, BadInputIsRefused)
{
  const auto expect_error = [](const std::string &text,
                               const std::string &needle) {
    try
      {
        const Scene        scene = read_scene_from_string(text, "bad.prm");
        std::ostringstream out;
        validate_scene(scene, out);
        FAIL() << "accepted: " << needle;
      }
    catch (const InputError &e)
      {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
          << e.what();
      }
  };
  const std::string box = "set Dimension = 2\nsubsection Receivers\n set "
                          "Points =\nend\nsubsection Geometry\n set Lower "
                          "corner = 0, 0\n set Upper corner = 3, 3\n";
  expect_error(box + "end\nsubsection SPH\n set Particle spacing = 0.5\nend\n"
                     "subsection Surface load\n set Boundary id = -1\n set "
                     "Center = 0, 0\nend\n",
               "fewer than 14 spacings");
  // 3 / 0.25 = 12 spacings: enough for order 4 only; the message says so.
  expect_error(box + "end\nsubsection SPH\n set Particle spacing = 0.25\nend\n"
                     "subsection Surface load\n set Boundary id = -1\n set "
                     "Center = 0, 0\nend\n",
               "or Summation by parts order = 4");
  expect_error(box + " set Particle jitter = 0.2\nend\nsubsection SPH\n set "
                     "Particle spacing = 0.25\nend\nsubsection Surface load\n "
                     "set Boundary id = -1\n set Center = 0, 0\nend\n",
               "Particle jitter");
}

#ifdef _OPENMP
TEST(SummationByParts, ResultsDoNotDependOnTheThreadCount)
{
  // Every sum of the default scheme runs in a fixed order: each output of
  // the operator is summed by one thread, the updates are element-wise and
  // the Lanczos estimate of the time step reduces over fixed blocks. So the
  // Lamb scene (spacing 0.25, dashpots, the square load, fourth-order time)
  // gives the same doubles with 1 and 2 threads. (At spacing 0.25 the
  // Lanczos vectors have 9 blocks: an OpenMP reduction over them, whose
  // order depends on the threads, changes the bound in its last bits and
  // fails this test, checked by hand; dt = End time / steps itself only
  // moves when the step count does.)
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_threads_" + std::to_string(::getpid()));
  const Scene scene = elastosph_test::paper_scene(
    "subsection SPH\n set Scheme = summation by parts\n"
    " set Particle spacing = 0.25\n set Smoothing length = 0.25\nend\n"
    "subsection Surface load\n set Time function = c6 bump\nend\n"
    "subsection Time\n set End time = 1.5\nend\n"
    "subsection Receivers\n set Points = 0, 0, 0; 2, 1, 0; 1.5, 0, -1\n"
    "end\nsubsection Output\n set Directory = " +
    dir.string() + "\n set Plot = false\nend\n");
  const Domain<3>                domain(scene);
  const int                      threads = omp_get_max_threads();
  std::vector<double>            dt, bound;
  std::vector<ReceiverSeries<3>> traces;
  for (const int t : {1, 2})
    {
      omp_set_num_threads(t);
      SPHSolver<3>       solver(scene, domain);
      std::ostringstream log;
      solver.run(log);
      dt.push_back(solver.time_step());
      bound.push_back(solver.time_step_bound());
      traces.push_back(solver.traces(false));
    }
  omp_set_num_threads(threads);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(bound[0], bound[1]);
  EXPECT_EQ(dt[0], dt[1]);
  ASSERT_EQ(traces[0].n_times(), traces[1].n_times());
  ASSERT_GT(traces[0].n_times(), 10u);
  double largest = 0;
  for (unsigned int r = 0; r < 3; ++r)
    for (unsigned int k = 0; k < traces[0].n_times(); ++k)
      for (unsigned int d = 0; d < 3; ++d)
        {
          EXPECT_EQ(traces[0].velocity(r, k)[d], traces[1].velocity(r, k)[d])
            << "receiver " << r << ", sample " << k;
          largest = std::max(largest, std::abs(traces[0].velocity(r, k)[d]));
        }
  // The traces are not trivially equal.
  EXPECT_GT(largest, 0.01);
}
#endif

TEST(SummationByParts, FilterSumsOverTheWholeKernelSupport)
{
  // The conservative filter (eq. 33) is the Shepard mean over the whole
  // kernel support, also on the lattice operator, whose own stencil lacks
  // the (+-1, +-1, +-1) neighbours (the sums on it were wrong before
  // session 17). One step from u = (y^2, 0, 0), v = 0 with Filter field =
  // displacement: in the interior L u = (2 mu, 0, 0) (exact for
  // quadratics) and L of that is 0 at the particles whose stencils do not
  // reach the faces' closure columns (the centre and its six neighbours,
  // 13 spacings from every face, beyond the reach of L f and the filter), so
  // the step gives y^2 + dt^2 2 mu / rho, and the filter adds alpha times the
  // kernel-weighted mean of (y_b - y_a)^2, summed here over the lattice.
  const double      s = 0.25, alpha = 0.1;
  const std::string text =
    "set Dimension = 3\n"
    "subsection Geometry\n set Lower corner = 0, 0, 0\n"
    " set Upper corner = 7, 7, 7\nend\n"
    "subsection SPH\n set Particle spacing = 0.25\n"
    " set Filter coefficient = 0.1\n set Filter field = displacement\nend\n"
    "subsection Boundary conditions\n set Free = 0, 1, 2, 3, 4, 5\n"
    " set Transmitting =\nend\n"
    "subsection Surface load\n set Boundary id = -1\nend\n"
    "subsection Receivers\n set Points =\nend\n";
  const Scene         scene = read_scene_from_string(text, "filter.prm");
  const Domain<3>     domain(scene);
  SPHSolver<3>        solver(scene, domain);
  const unsigned int  n = solver.discretization().n_particles();
  const auto         &x = solver.discretization().particles().position;
  std::vector<double> u0(3 * n, 0.0), v0(3 * n, 0.0);
  for (unsigned int a = 0; a < n; ++a)
    u0[3 * a] = x[a][1] * x[a][1];
  solver.set_state(u0, v0);
  solver.advance();

  // The cubic spline (eq. 38) at h = s: the weighted mean of dy^2.
  const auto W = [](const double q) {
    return q < 1   ? 1 - 1.5 * q * q + 0.75 * q * q * q
           : q < 2 ? 0.25 * std::pow(2 - q, 3)
                   : 0.0;
  };
  double sum = 0, moment = 0, moment_lattice_stencil = 0, sum_stencil = 0;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k)
        if (i != 0 || j != 0 || k != 0)
          {
            const double w = W(std::sqrt(double(i * i + j * j + k * k)));
            sum += w;
            moment += w * j * j * s * s;
            if (std::abs(i) + std::abs(j) + std::abs(k) < 3)
              {
                sum_stencil += w;
                moment_lattice_stencil += w * j * j * s * s;
              }
          }
  const double dt = solver.time_step(), mu = 1, rho = 1;
  double       worst = 0, checked = 0;
  for (unsigned int a = 0; a < n; ++a)
    if (x[a].distance(dealii::Point<3>(3.5, 3.5, 3.5)) < 0.3)
      {
        const double expected =
          x[a][1] * x[a][1] + dt * dt * 2 * mu / rho + alpha * moment / sum;
        worst =
          std::max(worst, std::abs(solver.displacement()[3 * a] - expected));
        EXPECT_NEAR(solver.displacement()[3 * a + 1], 0.0, 1e-13);
        ++checked;
      }
  std::cout << "[measured] filtered quadratic: alpha x mean dy^2 "
            << alpha * moment / sum << " (on the lattice stencil alone "
            << alpha * moment_lattice_stencil / sum_stencil
            << "), largest deviation at " << checked << " interior particles "
            << worst << "\n";
  EXPECT_EQ(checked, 7);
  // The two sums differ by far more than the tolerance.
  EXPECT_GT(std::abs(moment / sum - moment_lattice_stencil / sum_stencil),
            1e-4);
  EXPECT_LT(worst, 1e-12);
}

// Deconvolution (eq. 35) sharpens kernel averages: the other schemes'
// particle values are point values, and without the paper's virtual
// particles and kernel correction it multiplied values at the free
// surface (by 8 at the 2D default's load centre): refused.
TEST(SummationByParts, DeconvolutionIsRefused)
{
  for (const std::string scheme :
       {"summation by parts", "consistent", "weak form"})
    {
      try
        {
          read_scene_from_string("subsection SPH\n set Scheme = " + scheme +
                                   "\n set Deconvolution = true\nend\n",
                                 "deconv.prm");
          ADD_FAILURE() << scheme << ": Deconvolution = true was accepted";
        }
      catch (const std::exception &e)
        {
          const std::string what = e.what();
          EXPECT_NE(what.find("entry 'Deconvolution' in subsection 'SPH'"),
                    std::string::npos)
            << what;
          EXPECT_NE(what.find("Scheme = paper only"), std::string::npos)
            << what;
        }
      // false and auto are accepted.
      EXPECT_NO_THROW(
        read_scene_from_string("subsection SPH\n set Scheme = " + scheme +
                                 "\n set Deconvolution = false\nend\n",
                               "deconv.prm"));
    }
}

TEST(SummationByParts, SurfaceLoadIsVerticalOnEveryFace)
{
  // The surface load is (0, 0, -A f) on whichever face carries it, as in
  // the FEM solver: on the bottom face (id 4) too, where it pulls away from
  // the body (it followed the face normal in SPH before session 17, so the
  // two methods differed off the top face). Its total is -A (2 l)^2 f.
  for (const int id : {5, 4})
    {
      const std::string text =
        "set Dimension = 3\n"
        "subsection Geometry\n set Lower corner = -2, -2, -4\n"
        " set Upper corner = 2, 2, 0\nend\n"
        "subsection SPH\n set Particle spacing = 0.25\nend\n"
        "subsection Boundary conditions\n set Free = 4, 5\n"
        " set Transmitting = 0, 1, 2, 3\nend\n"
        "subsection Surface load\n set Boundary id = " +
        std::to_string(id) + "\n set Center = 0, 0, " + (id == 5 ? "0" : "-4") +
        "\n set Half width = 0.5\n set Time function = triangle\nend\n"
        "subsection Receivers\n set Points =\nend\n";
      with_nodal_load(text, [id](const auto &disc, const auto &force) {
        std::array<double, 3> total = {{0, 0, 0}};
        for (unsigned int a = 0; a < disc.n_particles(); ++a)
          for (unsigned int d = 0; d < 3; ++d)
            total[d] += disc.volume()[a] * force[3 * a + d];
        EXPECT_NEAR(total[0], 0.0, 1e-14) << "id " << id;
        EXPECT_NEAR(total[1], 0.0, 1e-14) << "id " << id;
        EXPECT_NEAR(total[2], -1.0, 1e-12) << "id " << id;
      });
    }
}

TEST(SummationByParts, InteriorSymbolIsTheNarrowSecondDifference)
{
  // Along a lattice axis each branch of the interior row is c^2 times the
  // symbol of the narrow second difference of the order (the same-axis
  // terms, doc/theory.md section 4): order 4 (-1, 16, -30, 16, -1) / 12,
  // order 6 (2, -27, 270, -490, 270, -27, 2) / 180. Off the axes the
  // relative phase error falls with the order's power of k: the ratio
  // between ks = pi/4 and pi/8 along [1 1] is 2^order to leading order.
  for (const unsigned int order : {4u, 6u})
    {
      const double s = 0.5;
      const Scene  scene =
        elastosph_test::free_box(2, 2 * box_cells(order), sbp_order(order), s);
      const auto   symbol = sph_lattice_symbol<2>(scene);
      const double cp2    = scene.material.p_wave_speed() *
                         scene.material.p_wave_speed(),
                   cs2 = scene.material.s_wave_speed() *
                         scene.material.s_wave_speed();
      const auto narrow = [&](const double t) {
        return order == 4 ? (30 - 32 * std::cos(t) + 2 * std::cos(2 * t)) / 12
                          : (490 - 540 * std::cos(t) + 54 * std::cos(2 * t) -
                             4 * std::cos(3 * t)) /
                              180;
      };
      double axis_error = 0;
      for (const double t : {0.3, 1.0, 2.0, 3.0})
        {
          const auto w2 = symbol.acoustic_branches({t / s, 0.0});
          axis_error =
            std::max({axis_error,
                      std::abs(w2[0] - cp2 * narrow(t) / (s * s)) / cp2,
                      std::abs(w2[1] - cs2 * narrow(t) / (s * s)) / cs2});
        }
      const auto phase_error = [&](const double t) {
        const double k = t / s;
        const auto   w2 =
          symbol.acoustic_branches({k / std::sqrt(2.0), k / std::sqrt(2.0)});
        return std::abs(std::sqrt(w2[1] / cs2) / k - 1);
      };
      const double ratio = phase_error(M_PI / 4) / phase_error(M_PI / 8);
      std::cout << "[measured] order " << order
                << ": largest axis difference from the narrow symbol "
                << axis_error << "; [1 1] shear phase error "
                << phase_error(M_PI / 4) << " at ks = pi/4, ratio to pi/8 "
                << ratio << " (2^order = " << std::pow(2.0, order) << ")\n";
      EXPECT_LT(axis_error, 1e-10);
      EXPECT_NEAR(std::log2(ratio), order, 0.3);
    }
}

// The optimised closure goes to the free face that carries the surface
// load (every free face without one): the particle volumes (the norm
// weights) at the loaded top, at the unloaded free side and in the middle
// show which closure each end of a lattice line has (first weights:
// optimised 0.260597 s, highest order 13649/43200 s).
TEST(SummationByParts, OptimisedClosureOnTheLoadedFaceOnly)
{
  const double s = 0.5, optimised = 0.260597, highest = 13649.0 / 43200;
  for (const bool loaded : {true, false})
    {
      const Scene scene = read_scene_from_string(
        "set Dimension = 2\n"
        "subsection Geometry\n set Lower corner = -4, -8\n"
        " set Upper corner = 4, 0\nend\n"
        "subsection SPH\n set Particle spacing = 0.5\nend\n"
        "subsection Surface load\n set Center = 0, 0\n set Boundary id = " +
          std::string(loaded ? "3" : "-1") +
          "\nend\n"
          "subsection Receivers\n set Points =\nend\n",
        "closures.prm");
      const elastosph_test::DiscretizationSetup<2> setup(scene);
      const auto &x = setup.disc.particles().position;
      // V = h_x(i) h_y(j): the top middle particle (0, 0) has the interior
      // weight s along x, the side middle one (-4, -4) s along y.
      std::map<std::pair<double, double>, double> volume;
      for (unsigned int a = 0; a < setup.disc.n_particles(); ++a)
        volume[{x[a][0], x[a][1]}] = setup.disc.volume()[a];
      EXPECT_NEAR(volume.at({0, 0}) / (s * s), optimised, 1e-6) << loaded;
      EXPECT_NEAR(volume.at({-4, -4}) / (s * s),
                  loaded ? highest : optimised,
                  1e-6)
        << loaded;
      EXPECT_NEAR(volume.at({4, -4}) / (s * s),
                  loaded ? highest : optimised,
                  1e-6)
        << loaded;
    }
}
