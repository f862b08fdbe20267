// Stability stress tests (issue 6): the analyser against the assembled
// operator, the time-step bracket, zero-energy modes, long-wave phase
// velocities, and the static drift of the transmitting boundary. Tests named
// StabilitySlow* take longer and are skipped in CI.
#include <elastosph/analysis/stability_analyzer.h>
#include <elastosph/boundary/surface_load.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/sph_solver.h>
#include <elastosph/time/stable_time_step.h>

#include "sph_test_tools.h"
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

using namespace elastosph;

namespace
{
  /**
   * The lattice row of an operator (the blocks read from the assembled SPH
   * operator by sph_lattice_symbol) applied on a periodic lattice of
   * n[0] x n[1] (x n[2]) sites: the assembled operator with its boundary
   * removed. dst = L src / rho.
   */
  template <int dim>
  struct PeriodicLattice
  {
    const LatticeSymbol<dim>          &symbol;
    std::array<unsigned int, dim>      n;
    std::vector<std::array<long, dim>> keys;

    PeriodicLattice(const LatticeSymbol<dim>           &symbol,
                    const std::array<unsigned int, dim> n)
      : symbol(symbol)
      , n(n)
    {
      for (const auto &e : symbol.entries)
        {
          std::array<long, dim> key;
          for (unsigned int d = 0; d < dim; ++d)
            key[d] = std::lround(e.offset[d] / symbol.spacing);
          keys.push_back(key);
        }
    }

    unsigned int
    n_sites() const
    {
      unsigned int s = 1;
      for (const auto m : n)
        s *= m;
      return s;
    }

    std::array<long, dim>
    site(unsigned int i) const
    {
      std::array<long, dim> x;
      for (unsigned int d = 0; d < dim; ++d)
        {
          x[d] = i % n[d];
          i /= n[d];
        }
      return x;
    }

    void
    apply(std::vector<double> &dst, const std::vector<double> &src) const
    {
      const double rho = symbol.mass[0];
      dst.assign(src.size(), 0.0);
      for (unsigned int i = 0; i < n_sites(); ++i)
        {
          const auto x = site(i);
          for (unsigned int e = 0; e < keys.size(); ++e)
            {
              unsigned int j = 0, f = 1;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const long m = n[d];
                  j += (((x[d] + keys[e][d]) % m + m) % m) * f;
                  f *= n[d];
                }
              const auto &B = symbol.entries[e].block;
              for (unsigned int r = 0; r < dim; ++r)
                for (unsigned int c = 0; c < dim; ++c)
                  dst[i * dim + r] += B[r * dim + c] * src[j * dim + c] / rho;
            }
        }
    }
  };

  /// The free box of the operator tests with the paper's corrections.
  Scene
  paper_free_box(const unsigned int dim,
                 const unsigned int cells,
                 const std::string &extra = "")
  {
    return elastosph_test::free_box(dim, cells, extra);
  }

  /// The same box with every face fixed (u = 0).
  Scene
  fixed_box(const unsigned int dim,
            const unsigned int cells,
            const std::string &extra = "")
  {
    Scene box = paper_free_box(dim, cells, extra);
    box.boundary.free_ids.clear();
    box.boundary.fixed_ids.clear();
    for (unsigned int id = 0; id < 2 * dim; ++id)
      box.boundary.fixed_ids.push_back(id);
    box.boundary.fixed_displacement = dim == 2 ? "0; 0" : "0; 0; 0";
    return box;
  }

  template <int dim>
  void
  check_symbol_against_power_iteration(const unsigned int n_periodic)
  {
    const Scene scene  = paper_free_box(dim, 4);
    const auto  symbol = sph_lattice_symbol<dim>(scene);
    // The row read from the assembled operator is translation invariant.
    EXPECT_LT(symbol.invariance_defect, 1e-12);
    const auto scan = scan_zone(symbol, dim == 3 ? 16 : 64);

    // The largest omega^2 over the wave vectors the periodic lattice
    // carries (k = 2 pi m / (N s)), from the symbol.
    std::array<unsigned int, dim> n;
    n.fill(n_periodic);
    const PeriodicLattice<dim> lattice(symbol, n);
    double                     grid_max = 0;
    for (unsigned int i = 0; i < lattice.n_sites(); ++i)
      {
        const auto              m = lattice.site(i);
        std::array<double, dim> k;
        for (unsigned int d = 0; d < dim; ++d)
          k[d] = 2 * M_PI * m[d] / (n_periodic * symbol.spacing);
        grid_max = std::max(grid_max, symbol.frequencies_squared(k).back());
      }
    const double power = largest_eigenvalue(
      [&](std::vector<double> &dst, const std::vector<double> &src) {
        lattice.apply(dst, src);
        for (auto &x : dst)
          x = -x;
      },
      lattice.n_sites() * dim,
      3000);
    std::cout << "[measured] " << dim << "D lattice symbol: zone max "
              << scan.max_eigenvalue << ", max on the " << n_periodic << "^"
              << dim << " periodic grid " << grid_max
              << ", power iteration of the periodic assembled row " << power
              << " (relative difference " << (power - grid_max) / grid_max
              << ")\n";
    EXPECT_NEAR(power, grid_max, 1e-6 * grid_max);
    // The zone max lies on the face centre k = (pi / s) e_d, which the
    // even periodic grid contains.
    EXPECT_NEAR(grid_max, scan.max_eigenvalue, 1e-9 * grid_max);

    // The operator itself on a larger free box, applied to plane waves
    // p cos(k . x): at particles whose support does not reach a face it
    // gives Re(S(k) p exp(i k . x_a)), the symbol's sum over its entries.
    const Scene box = paper_free_box(dim, dim == 3 ? 10 : 30);
    const elastosph_test::OperatorSetup<dim> setup(box);
    const auto inside = setup.interior(4 * symbol.spacing);
    ASSERT_FALSE(inside.empty());
    for (const double k_length : {0.7, 2.9})
      {
        std::array<double, dim> k, p;
        for (unsigned int d = 0; d < dim; ++d)
          {
            k[d] = k_length * (1.0 + 0.37 * d) / std::sqrt(double(dim));
            p[d] = 1.0 - 0.6 * d;
          }
        const auto phase = [&k](const auto &x) {
          double v = 0;
          for (unsigned int d = 0; d < dim; ++d)
            v += k[d] * x[d];
          return v;
        };
        const auto Lu =
          setup.apply([&](const dealii::Point<dim> &x, const unsigned int d) {
            return p[d] * std::cos(phase(x));
          });
        double worst = 0, size = 0;
        for (const unsigned int a : inside)
          for (unsigned int i = 0; i < dim; ++i)
            {
              const auto &x        = setup.disc->particles().position[a];
              double      expected = 0;
              for (const auto &e : symbol.entries)
                {
                  double shifted = phase(x);
                  for (unsigned int d = 0; d < dim; ++d)
                    shifted += k[d] * e.offset[d];
                  for (unsigned int j = 0; j < dim; ++j)
                    expected += e.block[i * dim + j] * p[j] * std::cos(shifted);
                }
              worst = std::max(worst, std::abs(Lu[a * dim + i] - expected));
              size  = std::max(size, std::abs(expected));
            }
        std::cout << "[measured] " << dim << "D plane wave |k| = " << k_length
                  << " on " << inside.size()
                  << " interior particles: max |L u - S(k) u| " << worst
                  << " of " << size << "\n";
        EXPECT_GT(size, 0.0);
        EXPECT_LT(worst, 1e-10 * size);
      }

    // The solver's bound on a free box (power iteration of the operator
    // with its boundary rows) against the lattice: documented, the boundary
    // rows lower the largest eigenvalue a little.
    const Domain<dim>    domain(box);
    const SPHSolver<dim> solver(box, domain);
    std::cout << "[measured] " << dim << "D free box: solver bound "
              << solver.time_step_bound() << ", lattice bound "
              << 2 / std::sqrt(scan.max_eigenvalue) << "\n";
    EXPECT_NEAR(solver.time_step_bound(),
                2 / std::sqrt(scan.max_eigenvalue),
                0.05 * solver.time_step_bound());
  }
} // namespace

// At a spacing that is not a binary fraction (0.2) the lattice neighbours
// at exactly the support radius 2 h come out of the neighbour search by
// rounding, on one side of a particle and not the other. The consistent
// scheme's rows have weights there (0.018 of a block of 136), so its
// operator was not translation invariant and its symbol had 4213 of 4290
// modes "growing". Now the pair at the radius is out on both sides: the
// same row as at spacing 0.25, omega^2 s^2 the same, no growing mode.
TEST(Stability, SymbolAtANonBinarySpacing)
{
  std::map<double, double> scaled_max;
  for (const double s : {0.25, 0.2})
    {
      std::ostringstream text;
      text << "set Dimension = 2\nsubsection SPH\n set Scheme = consistent\n"
           << " set Particle spacing = " << s << "\nend\n";
      const Scene scene  = read_scene_from_string(text.str(), "spacing.prm");
      const auto  symbol = sph_lattice_symbol<2>(scene);
      const auto  scan   = scan_zone(symbol, 64);
      std::cout << "[measured] consistent scheme, spacing " << s
                << ": invariance defect " << symbol.invariance_defect
                << ", omega^2 max " << scan.max_eigenvalue << ", "
                << scan.growing_modes << " growing of " << scan.n_samples
                << "\n";
      EXPECT_LT(symbol.invariance_defect, 1e-10) << s;
      EXPECT_EQ(scan.growing_modes, 0u) << s;
      scaled_max[s] = scan.max_eigenvalue * s * s;
    }
  EXPECT_NEAR(scaled_max[0.2], scaled_max[0.25], 1e-9 * scaled_max[0.25]);
}

TEST(Stability, SymbolMatchesAssembledOperator)
{
  check_symbol_against_power_iteration<2>(32);
  check_symbol_against_power_iteration<3>(12);
}

TEST(Stability, TimeStepBracket)
{
  // The paper's free box has growing modes from its boundary terms (rate
  // ~0.4 per unit time at s = h = 1, see SmallFreeBoxSpectrum), which would
  // mask the time-step effect over 10^4 steps. With every face fixed the
  // Gamma terms multiply u = 0 and the remaining operator is the symmetric
  // interior one, so the bracket measures the time step alone. The bound
  // is the analyser's (dense spectrum of the box's free unknowns); the
  // filter is off so nothing damps the top mode.
  for (const unsigned int dim : {2u, 3u})
    {
      const Scene box =
        fixed_box(dim, dim == 3 ? 6 : 10, " set Filter coefficient = 0\n");
      const BoxSpectrum spec = dim == 3 ? box_spectrum<3>(box, "fixed")
                                        : box_spectrum<2>(box, "fixed");
      EXPECT_EQ(spec.row.growing_modes, 0u);
      const auto run = [&](const double fraction) {
        return dim == 3
                 ? box_run<3>(box, "fixed", fraction, 10000, spec.row.dt_max)
                 : box_run<2>(box, "fixed", fraction, 10000, spec.row.dt_max);
      };
      const BoxRun below = run(0.95), above = run(1.05);
      std::cout << "[measured] " << dim << "D fixed box, bound "
                << spec.row.dt_max << ": at 0.95 amplification "
                << below.amplification << " after " << below.steps
                << " steps; at 1.05 amplification " << above.amplification
                << " after " << above.steps << " steps (rate "
                << above.growth_rate << ")\n";
      EXPECT_EQ(below.steps, 10000u);
      EXPECT_LT(below.amplification, 3.0);
      EXPECT_GT(above.amplification, 1e50);
      EXPECT_LT(above.steps, 2000u);
    }
}

TEST(Stability, LongWavePhaseVelocity)
{
  // A plane standing wave u = cos(k x) p on the periodic lattice of the
  // assembled interior row, stepped by central differences at a small dt:
  // its frequency, corrected for the leapfrog (omega = 2 / dt sin(omega_d
  // dt / 2)), against the symbol's P and S branches.
  const Scene              scene  = paper_free_box(3, 4);
  const auto               symbol = sph_lattice_symbol<3>(scene);
  const PeriodicLattice<3> lattice(symbol, {{40, 6, 6}});
  const double             k          = 2 * M_PI / (40 * symbol.spacing);
  const auto               waves      = symbol.acoustic_branches({{k, 0, 0}});
  const double             lambda_max = scan_zone(symbol, 12).max_eigenvalue;
  const double             dt         = 0.05 * 2 / std::sqrt(lambda_max);
  const unsigned int       n          = lattice.n_sites() * 3;
  for (const unsigned int polarisation : {0u, 1u})
    {
      std::vector<double> u(n, 0.0), v(n, 0.0), a(n), u0;
      for (unsigned int i = 0; i < lattice.n_sites(); ++i)
        u[i * 3 + polarisation] = std::cos(k * lattice.site(i)[0]);
      u0          = u;
      double u0u0 = 0;
      for (const double x : u0)
        u0u0 += x * x;
      // Leapfrog from rest: v^{1/2} = dt/2 a^0.
      lattice.apply(a, u);
      for (unsigned int i = 0; i < n; ++i)
        v[i] = 0.5 * dt * a[i];
      std::vector<double> crossings;
      double              q_old = 1, t = 0;
      while (crossings.size() < 4 && t < 1e3)
        {
          for (unsigned int i = 0; i < n; ++i)
            u[i] += dt * v[i];
          t += dt;
          lattice.apply(a, u);
          for (unsigned int i = 0; i < n; ++i)
            v[i] += dt * a[i];
          double q = 0;
          for (unsigned int i = 0; i < n; ++i)
            q += u[i] * u0[i];
          q /= u0u0;
          if ((q_old > 0) != (q > 0))
            crossings.push_back(t - dt * q / (q - q_old));
          q_old = q;
        }
      ASSERT_EQ(crossings.size(), 4u);
      // Crossings at (2 j + 1) pi / (2 omega_d).
      const double omega_d = 3 * M_PI / (crossings[3] - crossings[0]);
      const double omega   = 2 / dt * std::sin(0.5 * omega_d * dt);
      const double c_sim   = omega / k;
      const double c_sym   = std::sqrt(waves[polarisation]) / k;
      const double exact   = polarisation == 0 ? scene.material.p_wave_speed()
                                               : scene.material.s_wave_speed();
      std::cout << "[measured] " << (polarisation == 0 ? "P" : "S")
                << " wave, 40 particles per wavelength: simulated phase "
                   "velocity "
                << c_sim << ", symbol " << c_sym << " (relative difference "
                << (c_sim - c_sym) / c_sym << "), exact " << exact
                << " (the symbol's error " << (c_sym - exact) / exact * 100
                << " %: the k = 0 restoring force of the paper's scheme)\n";
      EXPECT_NEAR(c_sim, c_sym, 1e-4 * c_sym);
    }
  // An independent anchor for the symbol itself: at k -> 0 both branches
  // are the k = 0 restoring force, minus the lattice sum of the kernel
  // Hessians, mu tr H + (lambda + mu) H_xx, times the Shepard volume
  // (cubic symmetry: the same for P and S), computed here from the kernel.
  const double    s = symbol.spacing, h = scene.sph.h();
  const Kernel<3> kernel(scene.sph.kernel, h);
  double          hessians = 0, shepard = 0;
  const int       reach = int(std::ceil(kernel.support_radius() / s));
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int l = -reach; l <= reach; ++l)
        {
          const dealii::Tensor<1, 3> r({i * s, j * s, l * s});
          const auto                 H = kernel.hessian(r);
          hessians +=
            scene.material.lame_mu * trace(H) +
            (scene.material.lame_lambda + scene.material.lame_mu) * H[0][0];
          shepard += kernel.value(r.norm());
        }
  const double omega2_zero = -hessians / shepard / scene.material.density;
  const auto   at_zero     = symbol.acoustic_branches({{1e-8, 0, 0}});
  std::cout << "[measured] omega^2 at k -> 0: " << at_zero[0] << " (P), "
            << at_zero[1] << " (S), lattice sum " << omega2_zero << "\n";
  EXPECT_GT(omega2_zero, 0.01);
  EXPECT_NEAR(at_zero[0], omega2_zero, 1e-9 * omega2_zero);
  EXPECT_NEAR(at_zero[1], omega2_zero, 1e-9 * omega2_zero);
}

TEST(Stability, ZeroEnergyModes)
{
  // Near-zero eigenvalues of the assembled operator of a small free box,
  // against the rigid-body modes (3D: 6, 2D: 3). The paper's operator has
  // none: a rigid translation feels a force (k = 0 of the symbol is not
  // zero, InteriorPatchTests), which lifts the rigid modes, and there are
  // no spurious (hourglass) zero modes either. A consistent scheme must
  // show exactly the rigid modes here, and the consistent scheme does.
  struct Case
  {
    unsigned int dim;
    std::string  sph_lines;
    unsigned int expected_near_zero;
  };
  for (const Case &c : {Case{3, "", 0},
                        Case{2, "", 0},
                        Case{3, " set Scheme = consistent\n", 6},
                        Case{2, " set Scheme = consistent\n", 3}})
    {
      const Scene box = small_box_scene(paper_free_box(c.dim, 4, c.sph_lines),
                                        c.dim == 3 ? 5 : 7,
                                        false);
      const BoxSpectrum spec = c.dim == 3 ? box_spectrum<3>(box, "free")
                                          : box_spectrum<2>(box, "free");
      std::cout << "[measured] " << c.dim << "D free box"
                << (c.sph_lines.empty() ? " (paper)" : " (consistent)") << " ("
                << spec.n_dofs << " unknowns): " << spec.n_near_zero
                << " near-zero eigenvalues (|lambda| < 1e-8 max; rigid modes "
                << (c.dim == 3 ? 6 : 3) << "), smallest |lambda| "
                << spec.smallest_magnitude << " = "
                << spec.smallest_magnitude / spec.row.max_eigenvalue
                << " of the largest\n";
      EXPECT_EQ(spec.n_near_zero, c.expected_near_zero);
      if (c.expected_near_zero == 0)
        {
          EXPECT_GT(spec.smallest_magnitude, 1e-3 * spec.row.max_eigenvalue);
        }
    }

  // Checkerboards get a restoring force: on the lattice, every branch at
  // the zone's face, edge and corner centres has omega^2 well above zero.
  const Scene  scene      = paper_free_box(3, 4);
  const auto   symbol     = sph_lattice_symbol<3>(scene);
  const double lambda_max = scan_zone(symbol, 12).max_eigenvalue;
  const double pi         = M_PI / symbol.spacing;
  for (const std::array<double, 3> &k : {std::array<double, 3>{{pi, 0, 0}},
                                         std::array<double, 3>{{pi, pi, 0}},
                                         std::array<double, 3>{{pi, pi, pi}}})
    {
      const auto f = symbol.frequencies_squared(k);
      std::cout << "[measured] checkerboard k = (" << k[0] / pi << ", "
                << k[1] / pi << ", " << k[2] / pi << ") pi/s: omega^2 "
                << f.front() << " .. " << f.back() << " (max over the zone "
                << lambda_max << ")\n";
      EXPECT_GT(f.front(), 0.05 * lambda_max);
    }

  // And on the assembled operator of a free box: u = (-1)^(i+j+k) e_x at
  // the interior particles gives -(L u)_x / (rho u_x) equal at every one
  // of them and inside the corner's omega^2 range.
  const Scene         box = paper_free_box(3, 8);
  const Domain<3>     domain(box);
  const SPHSolver<3>  solver(box, domain);
  const auto         &ps = solver.discretization().particles();
  const unsigned int  np = solver.discretization().n_particles();
  std::vector<double> u(np * 3, 0.0), Lu(np * 3);
  for (unsigned int a = 0; a < np; ++a)
    {
      long parity = 0;
      for (unsigned int d = 0; d < 3; ++d)
        parity += std::lround(ps.position[a][d]);
      u[a * 3] = parity % 2 == 0 ? 1.0 : -1.0;
    }
  solver.spatial_operator().vmult(Lu, u);
  const auto corner = symbol.frequencies_squared({{pi, pi, pi}});
  double     lo = 1e300, hi = -1e300;
  for (unsigned int a = 0; a < np; ++a)
    {
      bool inside = true;
      for (unsigned int d = 0; d < 3; ++d)
        inside = inside && ps.position[a][d] > 2.5 && ps.position[a][d] < 5.5;
      if (!inside)
        continue;
      const double r = -Lu[a * 3] / (box.material.density * u[a * 3]);
      lo = std::min(lo, r), hi = std::max(hi, r);
    }
  std::cout << "[measured] checkerboard on the assembled operator: restoring "
               "omega^2 "
            << lo << " .. " << hi << " at the interior particles (symbol at "
            << "the corner " << corner.front() << " .. " << corner.back()
            << ")\n";
  EXPECT_GT(lo, 0.05 * lambda_max);
  EXPECT_NEAR(lo, hi, 1e-10 * hi);
  EXPECT_GE(lo, corner.front() * (1 - 1e-10));
  EXPECT_LE(hi, corner.back() * (1 + 1e-10));
}

TEST(Stability, TransmittingBoundaryStepLoadDrift)
{
  // A box on dashpots (five transmitting faces) under a constant traction
  // on its free top face, the paper's settings (filter 0.1). Dashpots carry
  // no static load, so a consistent scheme would let the body drift at the
  // terminal velocity F / sum(rho c A) of a rigid block on dashpots; the
  // paper's operator holds it (its k = 0 restoring force acts as a spring
  // to the ground). Measured: the mean vertical displacement and its drift
  // velocity over the second half of the run. (The consistent scheme is
  // not checked here: on this box its boundary rows have growing modes,
  // doc/stability.md.)
  const unsigned int cells = 6;
  std::ostringstream text;
  text << "set Dimension = 3\n"
       << "subsection Geometry\n set Lower corner = 0, 0, 0\n"
       << " set Upper corner = " << cells << ", " << cells << ", " << cells
       << "\nend\n"
       << "subsection Boundary conditions\n set Free = 5\n"
       << " set Transmitting = 0, 1, 2, 3, 4\nend\n"
       << "subsection Surface load\n set Boundary id = -1\n"
       << " set Center = 0, 0, 0\nend\n"
       << "subsection Traction\n set Boundary ids = 5\n"
       << " set Expression = 0; 0; -1\nend\n"
       << "subsection Receivers\n set Points =\nend\n"
       << "subsection SPH\n set Scheme = paper\n set Particle spacing = 1\n"
       << " set Smoothing length = 1\nend\n"
       << "subsection Time\n set End time = 300\nend\n";
  const Scene        scene = read_scene_from_string(text.str(), "drift.prm");
  const Domain<3>    domain(scene);
  SPHSolver<3>       solver(scene, domain);
  const unsigned int np      = solver.discretization().n_particles();
  const auto         mean_uz = [&]() {
    double s = 0;
    for (unsigned int a = 0; a < np; ++a)
      s += solver.displacement()[a * 3 + 2];
    return s / np;
  };
  const unsigned int n_steps = std::lround(300 / solver.time_step());
  double             at_half = 0, peak = 0;
  for (unsigned int s = 0; s < n_steps; ++s)
    {
      solver.advance(false);
      peak = std::max(peak, std::abs(mean_uz()));
      if (s == n_steps / 2)
        at_half = mean_uz();
    }
  const double at_end = mean_uz();
  const double drift =
    (at_end - at_half) / (0.5 * n_steps * solver.time_step());
  const double area = cells * cells;
  // F / sum(rho c A): the bottom's P dashpot and the four sides' S ones.
  const double rho = scene.material.density;
  const double terminal =
    area / (rho * scene.material.p_wave_speed() * area +
            4 * rho * scene.material.s_wave_speed() * area);
  std::cout << "[measured] step load on dashpots, t = 300: mean u_z " << at_end
            << " (peak " << peak << ", at t = 150 " << at_half
            << "), drift velocity over the second half " << drift
            << " (a rigid block on dashpots: " << -terminal << ")\n";
  ASSERT_TRUE(std::isfinite(at_end));
  // Bounded: the drift is below 1 % of the rigid terminal velocity.
  EXPECT_LT(std::abs(drift), 0.01 * terminal);

  // At rest the dashpots and the velocity filter exert nothing, so the run
  // must have reached the static solution of L u = -F, solved here densely
  // (the paper's operator has no rigid modes: the k = 0 force holds it).
  const auto        &M = *solver.spatial_operator().stored_matrix();
  const unsigned int n = 3 * np;
  Eigen::MatrixXd    L = Eigen::MatrixXd::Zero(n, n);
  for (unsigned int a = 0; a < np; ++a)
    for (unsigned int k = M.row_start[a]; k < M.row_start[a + 1]; ++k)
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          L(3 * a + i, 3 * M.col[k] + j) = M.block(k)[i * 3 + j];
  std::vector<double> F(n, 0.0);
  SurfaceLoad<3>(scene, solver.discretization()).add_to(300.0, F);
  const Eigen::VectorXd u_static =
    L.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(F.data(), n));
  double mean_static = 0, deviation = 0;
  for (unsigned int a = 0; a < np; ++a)
    mean_static += u_static(3 * a + 2) / np;
  for (unsigned int i = 0; i < n; ++i)
    deviation =
      std::max(deviation, std::abs(solver.displacement()[i] - u_static(i)));
  std::cout << "[measured] static solve: mean u_z " << mean_static
            << ", largest difference from the run at t = 300 " << deviation
            << " (largest |u| " << u_static.cwiseAbs().maxCoeff() << ")\n";
  EXPECT_NEAR(at_end, mean_static, 1e-6 * std::abs(mean_static));
  EXPECT_LT(deviation, 1e-6 * u_static.cwiseAbs().maxCoeff());
}

TEST(StabilitySlowJitter, JitteredFreeBoxSpectrum)
{
  // StabilityOptions::jitter: the particle generator's Particle jitter
  // (non-boundary particles of the small box moved by up to +-jitter
  // spacing, seed 1) before the quadrature data are built. Measured: the
  // growing modes of the free box and the bound, per jitter.
  for (const unsigned int dim : {2u, 3u})
    for (const double jitter : {0.0, 0.1, 0.2, 0.3})
      {
        StabilityOptions options;
        options.jitter  = jitter;
        const Scene box = small_box_scene(paper_free_box(dim, 4), 7, false);
        const BoxSpectrum spec = dim == 3
                                   ? box_spectrum<3>(box, "free", options)
                                   : box_spectrum<2>(box, "free", options);
        std::cout << "[measured] " << dim << "D free box, jitter " << jitter
                  << ": dt_max " << spec.row.dt_max << ", "
                  << spec.row.growing_modes << " growing modes, fastest rate "
                  << spec.row.max_growth_rate << "\n";
        // The paper's free box grows at every jitter (boundary terms).
        EXPECT_GT(spec.row.growing_modes, 0u);
      }
}

TEST(StabilitySlowLongRun, UndampedFreeBox)
{
  // 10^5 steps of the real stepping on a free 7^dim box at 0.9 of the
  // solver's bound, without and with the filter: the paper's free box grows
  // (boundary terms) without it, and the filter slows the growth.
  for (const unsigned int dim : {2u, 3u})
    {
      std::vector<double> rates;
      for (const double filter : {0.0, 0.1, 0.5})
        {
          const Scene box =
            small_box_scene(paper_free_box(dim,
                                           4,
                                           " set Filter coefficient = " +
                                             std::to_string(filter) + "\n"),
                            7,
                            false);
          const BoxRun run = dim == 3 ? box_run<3>(box, "free", 0.9, 100000)
                                      : box_run<2>(box, "free", 0.9, 100000);
          std::cout << "[measured] " << dim << "D free box, filter " << filter
                    << ", 1e5 steps at 0.9 of the bound: amplification "
                    << run.amplification << " after " << run.steps
                    << " steps, growth rate " << run.growth_rate << "\n";
          if (filter == 0.0)
            {
              EXPECT_FALSE(run.stable);
            }
          rates.push_back(run.growth_rate);
        }
      EXPECT_LT(rates[1], rates[0]) << dim << "D";
      EXPECT_LT(rates[2], rates[1]) << dim << "D";
    }
}

namespace
{
  // The consistent scheme's free 7 x 7 box, s = h = 0.5, no filter, with
  // SPH/Stabilization = @p beta.
  Scene
  consistent_box_2d(const std::string &beta)
  {
    return elastosph_test::free_box(
      2,
      6,
      " set Scheme = consistent\n set Filter coefficient = 0\n"
      " set Stabilization = " +
        beta + "\n",
      0.5);
  }
} // namespace

TEST(Stability, ResidualDampingRemoves2DGrowingModes)
{
  // Consistent scheme, free 7 x 7 box, s = h = 0.5, no filter: its growing
  // modes are oscillatory (complex pairs, doc/theory.md). The damping by
  // the MLS residual (SPH/Stabilization = 0.3) removes all of them (that R
  // leaves quadratic motion, the rigid modes among it, undamped is the
  // next test).
  const auto spectrum = [](const std::string &beta) {
    return box_spectrum<2>(consistent_box_2d(beta), "free");
  };
  const BoxSpectrum without = spectrum("0"), with = spectrum("0.3");
  std::cout << "[measured] 2D consistent free box: growing modes "
            << without.row.growing_modes << " (rate "
            << without.row.max_growth_rate << ") without, "
            << with.row.growing_modes << " (rate " << with.row.max_growth_rate
            << ") with Stabilization = 0.3\n";
  EXPECT_GT(without.row.growing_modes, 0u);
  EXPECT_GT(without.row.max_growth_rate, 0.05);
  EXPECT_EQ(with.row.growing_modes, 0u);
}

TEST(Stability, ResidualDampingKeepsQuadraticMotionUndamped)
{
  // A quadratic velocity field feels no stabilization force: one step of
  // the consistent scheme on a free box gives the same velocity with and
  // without it (R reproduces quadratics to round-off). A cubic one does
  // feel it (the positive control: the damping is on).
  const auto step = [](const std::string &beta, const bool cubic) {
    const Scene         box = consistent_box_2d(beta);
    const Domain<2>     domain(box);
    SPHSolver<2>        solver(box, domain);
    const auto         &x = solver.discretization().particles().position;
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(2 * n, 0.0), v(2 * n);
    for (unsigned int a = 0; a < n; ++a)
      {
        v[2 * a]     = 0.1 + 0.2 * x[a][0] - 0.05 * x[a][0] * x[a][1];
        v[2 * a + 1] = -0.3 * x[a][1] * x[a][1] + 0.1 * x[a][0];
        if (cubic)
          v[2 * a] += 0.2 * x[a][0] * x[a][0] * x[a][0];
      }
    solver.set_state(u, v);
    solver.advance(false);
    return solver.velocity();
  };
  const auto difference = [](const std::vector<double> &a,
                             const std::vector<double> &b) {
    double diff = 0, scale = 0;
    for (unsigned int i = 0; i < a.size(); ++i)
      {
        diff  = std::max(diff, std::abs(a[i] - b[i]));
        scale = std::max(scale, std::abs(a[i]));
      }
    return diff / scale;
  };
  const double quadratic = difference(step("0", false), step("1", false));
  const double cubic     = difference(step("0", true), step("1", true));
  std::cout << "[measured] stabilization's effect on one step: quadratic "
            << quadratic << ", cubic " << cubic << " (relative)\n";
  EXPECT_LT(quadratic, 1e-10);
  EXPECT_GT(cubic, 1e-6);
}

TEST(Stability, ResidualDampingEntersTheStepBound)
{
  // The damping beta (c_p / h) R is explicit: with leapfrog a mode of
  // frequency omega and rate mu needs dt^2 omega^2 + 2 dt mu <= 4, so the
  // bound shrinks with beta (SPHSolver::time_step_bound(), mu from the row
  // sums of R). 2D consistent box, s = h = 0.5, random start: stable at the
  // bound, unstable at 0.9 of the undamped bound (the default step before
  // the damping counted). Measured: the true limit lies at 1.1-1.3 (beta 1)
  // and 1.3-1.6 (beta 3) of the bound.
  const auto peak = [](const Scene &box, const double dt) {
    Scene s                = box;
    s.time.time_step       = dt;
    s.time.force_time_step = true;
    s.time.end_time        = 1e6;
    const Domain<2>     domain(s);
    SPHSolver<2>        solver(s, domain);
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(2 * n), v(2 * n, 0.0);
    for (unsigned int i = 0; i < 2 * n; ++i)
      u[i] = std::sin(1.7 * i * i + 0.3 * i);
    solver.set_state(u, v);
    for (unsigned int k = 0; k < 3000; ++k)
      solver.advance(false);
    double m = 0;
    for (const double x : solver.displacement())
      m = std::isfinite(x) ? std::max(m, std::abs(x)) : HUGE_VAL;
    return m;
  };
  for (const std::string beta : {"1", "3"})
    {
      const Scene     box = consistent_box_2d(beta);
      const Domain<2> domain(box);
      SPHSolver<2>    probe(box, domain);
      const double    bound    = probe.time_step_bound();
      const double    undamped = 2 / std::sqrt(probe.largest_eigenvalue());
      const double    at_bound = peak(box, bound);
      const double    beyond   = peak(box, 0.9 * undamped);
      std::cout << "[measured] Stabilization " << beta << ": bound " << bound
                << " (undamped " << undamped << "), max|u| after 3000 steps "
                << at_bound << " at the bound, " << beyond
                << " at 0.9 of the undamped bound\n";
      EXPECT_LT(bound, 0.9 * undamped);
      // Bounded: the damped modes decay, the rigid drift the start excites
      // grows linearly (about 1e3 here).
      EXPECT_LT(at_bound, 1e4);
      EXPECT_GT(beyond, 1e8);

      // The fourth-order integrator keeps leapfrog's damped bound: its
      // x (1 - x / 12) reaches 3 below its undamped limit, so scaling that
      // limit instead blows up at beta = 1 (dt 0.333 at step 30).
      Scene fourth              = box;
      fourth.time.integrator    = Integrator::fourth_order;
      fourth.sph.allow_unstable = true;
      const Domain<2> same(fourth);
      SPHSolver<2>    probe4(fourth, same);
      EXPECT_DOUBLE_EQ(probe4.time_step_bound(), bound);
      const double fourth_at_bound = peak(fourth, bound);
      std::cout << "[measured] fourth order, Stabilization " << beta
                << ": max|u| " << fourth_at_bound << " at the bound\n";
      EXPECT_LT(fourth_at_bound, 1e4);
    }
}
