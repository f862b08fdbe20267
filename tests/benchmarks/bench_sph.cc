// SPH micro-benchmarks against the roofline measured in this binary
// (roofline.h): the time step and both operator representations, set-up
// cost against N split into its parts, and what each switched-off feature
// costs. Run: build/tests/benchmarks/elastosph_bench_sph (doc/benchmarks.md
// has the command and the measured tables).
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/sph_solver.h>
#include <elastosph/time/stable_time_step.h>

#include "roofline.h"
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

using namespace elastosph;

namespace
{
  // A free cube of cells^3 cells at spacing 1 (N = (cells + 1)^3), filter
  // off; @p extra is appended (later sets win).
  Scene
  cube(const unsigned int cells,
       const std::string &scheme,
       const std::string &extra = "")
  {
    std::ostringstream text;
    text << "subsection Geometry\n set Lower corner = 0, 0, 0\n"
         << " set Upper corner = " << cells << ", " << cells << ", " << cells
         << "\nend\nsubsection Surface load\n set Boundary id = -1\nend\n"
         << "subsection Receivers\n set Points =\nend\n"
         << "subsection SPH\n set Scheme = " << scheme
         << "\n set Particle spacing = 1\n set Smoothing length = 1\n"
         << (scheme == "paper" ? " set Virtual layers = 0\n" : "")
         << " set Filter coefficient = 0\nend\n"
         << extra;
    return read_scene_from_string(text.str(), "bench.prm");
  }

  /*
   * Traffic and work of one row (particle) of the block product y = M x,
   * 3 x 3 blocks: 72 B of values and a 4 B column index per block, a 4 B
   * row start, x_a read once (24 B: the gathered x_b of a row's neighbours
   * are assumed reused from cache, the lattice ordering makes them close)
   * and y_a written (24 B). 9 FMAs = 18 flops per block.
   */
  double
  block_bytes_per_row(const BlockSparseMatrix<3> &M)
  {
    return 76.0 * M.n_blocks() / M.n_rows() + 4 + 48;
  }
  double
  block_flops_per_row(const BlockSparseMatrix<3> &M)
  {
    return 18.0 * M.n_blocks() / M.n_rows();
  }

  // Blocks per row for rows without a boundary particle in their kernel
  // support (no Gamma terms) and for the others.
  void
  boundary_block_counters(benchmark::State           &state,
                          const SPHDiscretization<3> &disc,
                          const BlockSparseMatrix<3> &M)
  {
    const auto  &nb       = disc.neighbors();
    double       interior = 0, interior_blocks = 0, other_blocks = 0;
    unsigned int interior_max = 0;
    for (unsigned int a = 0; a < disc.n_particles(); ++a)
      {
        bool near = false;
        for (unsigned int k = nb.start[a]; k < nb.start[a + 1] && !near; ++k)
          near = disc.on_boundary(nb.index[k]);
        const unsigned int blocks = M.row_start[a + 1] - M.row_start[a];
        if (near)
          other_blocks += blocks;
        else
          {
            ++interior;
            interior_blocks += blocks;
            interior_max = std::max(interior_max, blocks);
          }
      }
    const double n                        = disc.n_particles();
    state.counters["interior_rows_%"]     = 100 * interior / n;
    state.counters["blocks/interior_row"] = interior_blocks / interior;
    state.counters["max_blocks/int_row"]  = interior_max;
    state.counters["blocks/boundary_row"] = other_blocks / (n - interior);
    state.counters["blocks/row"]          = double(M.n_blocks()) / n;
  }

  // One time step (operator application, update) per iteration.
  //
  // A free cube's solver with a smooth initial displacement, one step
  // taken (warm caches), ready to be timed.
  struct SteppingCube
  {
    Scene        scene;
    Domain<3>    domain;
    SPHSolver<3> solver;
    unsigned int n;

    SteppingCube(const unsigned int cells,
                 const std::string &scheme,
                 const std::string &extra = "")
      : scene(cube(cells, scheme, extra))
      , domain(scene)
      , solver(scene, domain)
      , n(solver.discretization().n_particles())
    {
      std::vector<double> u(3 * n, 0.0), v(3 * n, 0.0);
      for (unsigned int i = 0; i < u.size(); ++i)
        u[i] = 1e-3 * std::sin(0.1 * i);
      solver.set_state(u, v);
      solver.advance(false);
    }

    // Seconds for the benchmark's iterations, one step each.
    double
    time_steps(benchmark::State &state)
    {
      const auto start = bench::Clock::now();
      for (auto _ : state)
        solver.advance(false);
      return bench::seconds_since(start);
    }
  };

  // Bytes per particle-step: the block product (above, without its own
  // 48 B of vector traffic) plus 13 vector passes of 24 B in advance():
  // L u reads u and writes Lu (2), force = Lu (2), v_new = v_half + c force
  // (3), v_now = (v_new + v_half) / 2 (3), u += dt v_half (3). Flops: the
  // product plus 18 per particle for the three updates.
  void
  sph_step(benchmark::State &state, const std::string &scheme)
  {
    SteppingCube       c(state.range(0), scheme);
    const double       seconds = c.time_steps(state);
    const unsigned int n       = c.n;
    const auto        &solver  = c.solver;
    const auto        &M       = solver.spatial_operator().block_matrix();
    bench::set_roofline_counters(state,
                                 seconds,
                                 n,
                                 block_bytes_per_row(M) - 48 + 13 * 24,
                                 block_flops_per_row(M) + 18,
                                 bench::all_threads());
    state.counters["particles"] = n;
    boundary_block_counters(state, solver.discretization(), M);
  }

  // The assembled representation alone: one block product L u.
  void
  assembled_apply(benchmark::State &state, const std::string &scheme)
  {
    const unsigned int         cells = state.range(0);
    const Scene                scene = cube(cells, scheme);
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const VeryWeakOperator<3>  op(disc, scene.material);
    std::vector<double>        u(3 * disc.n_particles(), 1.0), Lu(u.size());
    op.vmult(Lu, u);
    const auto start = bench::Clock::now();
    for (auto _ : state)
      {
        op.vmult(Lu, u);
        benchmark::DoNotOptimize(Lu.data());
      }
    const double seconds = bench::seconds_since(start);
    const auto  &M       = op.block_matrix();
    bench::set_roofline_counters(state,
                                 seconds,
                                 disc.n_particles(),
                                 block_bytes_per_row(M),
                                 block_flops_per_row(M),
                                 bench::all_threads());
    state.counters["particles"]  = disc.n_particles();
    state.counters["blocks/row"] = double(M.n_blocks()) / disc.n_particles();
  }

  // One time step of the classic weak form (Scheme = weak form): matrix-free,
  // two neighbour passes per operator application.
  void
  sph_step_weak_form(benchmark::State &state)
  {
    SteppingCube c(state.range(0), "weak form");
    c.time_steps(state);
    const unsigned int n     = c.n;
    const auto        &op    = c.solver.spatial_operator();
    const double       pairs = op.col().size();
    // Both passes stream the pair data (column, V_b g_ab); pass 1 reads B
    // and writes P, pass 2 reads P; plus the update's six vectors.
    const double bytes =
      2 * pairs * (4 + 8 * 3) + 8.0 * n * (9 + 9 + 9) + 8.0 * 3 * n * 6;
    state.counters["particles"] = n;
    state.counters["Mparticle-steps/s"] =
      benchmark::Counter(1e-6 * n * state.iterations(),
                         benchmark::Counter::kIsRate);
    state.counters["GB/s"]      = benchmark::Counter(bytes * state.iterations(),
                                                benchmark::Counter::kIsRate);
    state.counters["pairs/row"] = pairs / n;
    state.counters["operator_MB"] = 1e-6 * op.memory_consumption();
  }

  // One time step of the default scheme (Scheme = summation by parts):
  // matrix-free, two passes along lattice lines per application. Counted per
  // interior particle: pass 1 gathers the 9 gradient entries (4-point
  // stencils, 36 FMAs) and applies Hooke's law without the same-axis terms
  // (~20 flops), writing the 9 entries of P; pass 2 applies D^T (36 FMAs)
  // and the same-axis compact 5-point second difference per axis and
  // component (45 FMAs). Bytes: u read in
  // both passes (48), H sigma written and read (144), the inverse norm read
  // twice (16) and Lu written (24), plus the update's 13 x 24 B.
  // The (2,4) operator with leapfrog (session 4's default), which the
  // counters count; sph_step_default times the current default.
  void
  sph_step_summation_by_parts(benchmark::State &state)
  {
    SteppingCube       c(state.range(0),
                   "summation by parts",
                   "subsection SPH\n set Summation by parts order = 4\nend\n"
                         "subsection Time\n set Integrator = leapfrog\nend\n");
    const double       seconds = c.time_steps(state);
    const unsigned int n       = c.n;
    bench::set_roofline_counters(state,
                                 seconds,
                                 n,
                                 48 + 144 + 16 + 24 + 13 * 24,
                                 2 * 36 + 20 + 2 * 36 + 2 * 45 + 18,
                                 bench::all_threads());
    state.counters["particles"] = n;
    state.counters["operator_MB"] =
      1e-6 * c.solver.spatial_operator().memory_consumption();
  }

  // The default scheme's step: (3,6) operator, fourth-order integrator (two
  // operator applications and the v^n correction per step). Time only.
  void
  sph_step_default(benchmark::State &state)
  {
    SteppingCube c(state.range(0), "summation by parts");
    c.time_steps(state);
    state.counters["particles"] = c.n;
    state.counters["operator_MB"] =
      1e-6 * c.solver.spatial_operator().memory_consumption();
  }

  // The default scheme's operator alone: one L u per iteration (free cube),
  // to split sph_step_default into the operator and the update.
  void
  sph_apply_default(benchmark::State &state)
  {
    SteppingCube        c(state.range(0), "summation by parts");
    const auto         &op = c.solver.spatial_operator();
    std::vector<double> u(3 * c.n), Lu(3 * c.n);
    for (unsigned int i = 0; i < u.size(); ++i)
      u[i] = std::sin(0.1 * i);
    for (auto _ : state)
      {
        op.vmult(Lu, u);
        benchmark::DoNotOptimize(Lu.data());
      }
    state.counters["particles"] = c.n;
  }

  // The alternative representation: the paper's operator applied without
  // storing it, recomputing K (and Gamma) from the cached neighbour lists
  // every application. Compared with assembled_apply.
  //
  // Bytes per row: a 4 B neighbour index per pair and a 4 B start, x_a
  // (24), u_a (24), Lu_a (24), V_a (8), alpha_a (8), s_a (24), the patch
  // start (4) (x_b, u_b, V_b gathered from cache). Flops per pair, counted
  // from the source for an interior pair: r and |r| 9, kernel derivatives
  // ~12, the Hessian 3 x 3 from them ~20, trace 2, H u_b 15, the material
  // combination and V_b 12, alpha_a and the accumulation 6: ~76; boundary
  // pairs (Gamma) are not counted.
  void
  matrix_free_apply(benchmark::State &state)
  {
    const unsigned int                cells = state.range(0);
    const Scene                       scene = cube(cells, "paper");
    const Domain<3>                   domain(scene);
    const SPHDiscretization<3>        disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const VeryWeakOperator<3>         assembled(disc, scene.material);
    const unsigned int                n  = disc.n_particles();
    const auto                       &x  = disc.particles().position;
    const auto                       &nb = disc.neighbors();
    std::vector<dealii::Tensor<1, 3>> s(n);
    for (unsigned int b = 0; b < n; ++b)
      if (disc.on_boundary(b))
        s[b] = disc.vector_area(b);
    std::vector<double> u(3 * n), Lu(3 * n), ref(3 * n);
    for (unsigned int i = 0; i < u.size(); ++i)
      u[i] = std::sin(0.1 * i);
    const double lambda = 1, mu = 1;
    const auto   apply = [&]() {
#pragma omp parallel for schedule(static)
      for (unsigned int a = 0; a < n; ++a)
        {
          dealii::Tensor<1, 3> acc;
          for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
            {
              const unsigned int b = nb.index[k];
              if (b >= n)
                continue;
              const dealii::Tensor<1, 3> r  = x[a] - x[b];
              const auto                 H  = disc.kernel().hessian(r);
              const double               tr = trace(H);
              dealii::Tensor<1, 3> ub({u[3 * b], u[3 * b + 1], u[3 * b + 2]});
              dealii::Tensor<1, 3> f =
                disc.volume()[b] * (mu * tr * ub + (lambda + mu) * (H * ub));
              if (disc.on_boundary(b))
                {
                  const auto g = disc.kernel().gradient(r);
                  f += mu * (s[b] * g) * ub + mu * (g * ub) * s[b] +
                       lambda * (s[b] * ub) * g;
                }
              acc += disc.alpha()[a] * f;
            }
          for (unsigned int d = 0; d < 3; ++d)
            Lu[3 * a + d] = acc[d];
        }
    };
    apply();
    assembled.vmult(ref, u);
    double err = 0;
    for (unsigned int i = 0; i < u.size(); ++i)
      err = std::max(err, std::abs(ref[i] - Lu[i]));
    const auto start = bench::Clock::now();
    for (auto _ : state)
      {
        apply();
        benchmark::DoNotOptimize(Lu.data());
      }
    const double seconds = bench::seconds_since(start);
    const double pairs   = double(nb.index.size()) / n;
    bench::set_roofline_counters(state,
                                 seconds,
                                 n,
                                 4 * pairs + 120,
                                 76 * pairs,
                                 bench::all_threads());
    state.counters["max_diff_to_assembled"] = err;
    state.counters["pairs/row"]             = pairs;
  }

  // Per-particle cost of a set-up part (wall time / iterations / N).
  void
  per_particle(benchmark::State  &state,
               const double       seconds,
               const unsigned int n)
  {
    state.counters["particles"]   = n;
    state.counters["us/particle"] = 1e6 * seconds / state.iterations() / n;
  }

  void
  setup_particles(benchmark::State &state, const std::string &scheme)
  {
    const Scene     scene = cube(state.range(0), scheme);
    const Domain<3> domain(scene);
    unsigned int    n     = 0;
    const auto      start = bench::Clock::now();
    for (auto _ : state)
      {
        const auto particles = generate_particles(scene, domain);
        n                    = particles.n_real();
        benchmark::DoNotOptimize(particles.position.data());
      }
    per_particle(state, bench::seconds_since(start), n);
  }

  void
  setup_neighbour_search(benchmark::State &state, const std::string &scheme)
  {
    const Scene     scene = cube(state.range(0), scheme);
    const Domain<3> domain(scene);
    const auto      particles = generate_particles(scene, domain);
    const Kernel<3> kernel(scene.sph.kernel, scene.sph.h());
    const auto      start = bench::Clock::now();
    for (auto _ : state)
      {
        NeighborList list;
        list.build(particles.position,
                   particles.n_real(),
                   kernel.support_radius());
        benchmark::DoNotOptimize(list.index.data());
      }
    per_particle(state, bench::seconds_since(start), particles.n_real());
  }

  // The quadrature data (neighbour search included: it is part of it).
  void
  setup_discretization(benchmark::State &state, const std::string &scheme)
  {
    const Scene     scene = cube(state.range(0), scheme);
    const Domain<3> domain(scene);
    const auto      particles = generate_particles(scene, domain);
    const auto      start     = bench::Clock::now();
    for (auto _ : state)
      {
        const SPHDiscretization<3> disc(scene, domain, particles);
        benchmark::DoNotOptimize(disc.volume().data());
      }
    per_particle(state, bench::seconds_since(start), particles.n_real());
  }

  void
  setup_operator_assembly(benchmark::State &state, const std::string &scheme)
  {
    const Scene                scene = cube(state.range(0), scheme);
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const auto                 start = bench::Clock::now();
    for (auto _ : state)
      {
        const VeryWeakOperator<3> op(disc, scene.material);
        benchmark::DoNotOptimize(op.block_matrix().values.data());
      }
    per_particle(state, bench::seconds_since(start), disc.n_particles());
  }

  // The step-size estimate exactly as SPHSolver does it
  // (stable_step_eigenvalue: Lanczos for the volume-symmetric schemes, 200
  // power iterations for the very-weak forms).
  void
  setup_step_eigenvalue(benchmark::State &state, const std::string &scheme)
  {
    const Scene                scene = cube(state.range(0), scheme);
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const auto                 op = create_sph_operator(disc, scene.material);
    double                     value = 0;
    const auto                 start = bench::Clock::now();
    for (auto _ : state)
      value = stable_step_eigenvalue(*op, disc.volume(), scene.material.density)
                .value;
    per_particle(state, bench::seconds_since(start), disc.n_particles());
    state.counters["lambda_max"] = value;
  }

  // The W_ab V_b table SPHSolver's constructor builds for the filter and
  // the deconvolution, replicated here: it is built even when both are
  // off (filter 0, deconvolution false).
  void
  setup_smoothing_weights(benchmark::State &state, const std::string &scheme)
  {
    const Scene                scene = cube(state.range(0), scheme);
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene,
                                    domain,
                                    generate_particles(scene, domain));
    const VeryWeakOperator<3>  op(disc, scene.material);
    const auto                &matrix = op.block_matrix();
    const auto                &ps     = disc.particles();
    std::vector<double>        weight;
    const auto                 start = bench::Clock::now();
    for (auto _ : state)
      {
        weight.assign(matrix.n_blocks(), 0.0);
        for (unsigned int a = 0; a < disc.n_particles(); ++a)
          for (unsigned int k = matrix.row_start[a];
               k < matrix.row_start[a + 1];
               ++k)
            {
              const unsigned int b = matrix.col[k];
              weight[k]            = b == a ? 0.0
                                            : disc.kernel().value(
                                     ps.position[a].distance(ps.position[b])) *
                                     disc.volume()[b];
            }
        benchmark::DoNotOptimize(weight.data());
      }
    per_particle(state, bench::seconds_since(start), disc.n_particles());
    state.counters["MB"]          = 8e-6 * matrix.n_blocks();
    state.counters["operator_MB"] = 1e-6 * matrix.memory_consumption();
  }

  // The whole SPHSolver constructor, to check that the parts add up.
  void
  setup_solver(benchmark::State &state, const std::string &scheme)
  {
    const Scene     scene = cube(state.range(0), scheme);
    const Domain<3> domain(scene);
    unsigned int    n     = 0;
    const auto      start = bench::Clock::now();
    for (auto _ : state)
      {
        const SPHSolver<3> solver(scene, domain);
        n = solver.discretization().n_particles();
      }
    per_particle(state, bench::seconds_since(start), n);
  }

  // "A feature switched off costs nothing", in advance(): the paper's
  // scheme on the free cube (filter 0, no dashpots, no load) against the
  // same cube with one feature on.
  const std::vector<std::pair<std::string, std::string>> step_features = {
    {"baseline", ""},
    {"transmitting_5_faces",
     "subsection Boundary conditions\n set Transmitting = 0, 1, 2, 3, 4\n"
     "end\n"},
    {"filter_0.1", "subsection SPH\n set Filter coefficient = 0.1\nend\n"}};

  void
  feature_step(benchmark::State &state, const unsigned int variant)
  {
    const Scene scene =
      cube(state.range(0), "paper", step_features[variant].second);
    const Domain<3>     domain(scene);
    SPHSolver<3>        solver(scene, domain);
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(3 * n, 0.0), v(3 * n, 0.0);
    for (unsigned int i = 0; i < u.size(); ++i)
      u[i] = 1e-3 * std::sin(0.1 * i);
    solver.set_state(u, v);
    solver.advance(false);
    for (auto _ : state)
      solver.advance(false);
    // Dashpot rows: particles with a patch on a transmitting id.
    const auto  &ps   = solver.discretization().particles();
    unsigned int rows = 0;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int p = ps.patch_start[a]; p < ps.patch_start[a + 1]; ++p)
        if (scene.boundary.kind(ps.patches[p].boundary_id) ==
            BoundaryKind::transmitting)
          {
            ++rows;
            break;
          }
    state.counters["particles"]    = n;
    state.counters["dashpot_rows"] = rows;
    state.SetLabel(step_features[variant].first);
  }

  // Features that act in run() only (receiver sampling, snapshots): one
  // whole run per iteration, from a fresh solver, timed per step with the
  // solver's own stepping time (which leaves out receivers, snapshots and
  // files); the output time is a counter. Two receivers off the lattice,
  // sampled every step, energy rows off.
  const std::vector<std::pair<std::string, std::string>> run_features = {
    {"deconvolution_off", "subsection SPH\n set Deconvolution = false\nend\n"},
    {"deconvolution_on", "subsection SPH\n set Deconvolution = true\nend\n"},
    {"snapshots_off",
     "subsection SPH\n set Deconvolution = false\nend\n"
     "subsection Output\n set Snapshot interval = 0\nend\n"},
    {"snapshots_interval_25",
     "subsection SPH\n set Deconvolution = false\nend\n"
     "subsection Output\n set Snapshot interval = 25\nend\n"}};

  void
  feature_run(benchmark::State &state, const unsigned int variant)
  {
    const unsigned int cells = state.range(0);
    const std::string  dir   = (std::filesystem::temp_directory_path() /
                             ("elastosph_bench_" + std::to_string(::getpid())))
                              .string();
    const double       c = 0.5 * cells + 0.3;
    std::ostringstream extra;
    extra << "subsection Receivers\n set Points = " << c << ", " << c << ", "
          << c << "; " << c + 5 << ", " << c << ", " << c
          << "\n set Interval = 0\nend\n"
          << "subsection Output\n set Directory = " << dir
          << "\n set Energy interval = 0\n set Plot = false\nend\n"
          << "subsection Time\n set End time = 50\nend\n"
          << run_features[variant].second;
    const Scene        scene = cube(cells, "paper", extra.str());
    const Domain<3>    domain(scene);
    double             output = 0, steps = 0, stepping = 0;
    unsigned int       raw = 0, sharp = 0;
    std::ostringstream log;
    for (auto _ : state)
      {
        SPHSolver<3> solver(scene, domain);
        solver.run(log);
        for (const auto &v : solver.summary())
          {
            if (v.first == "output_s")
              output += v.second;
            if (v.first == "stepping_s")
              stepping = v.second;
            if (v.first == "steps")
              steps = v.second;
          }
        raw   = solver.receiver_stencil(0).raw.size();
        sharp = solver.receiver_stencil(0).sharp.size();
        state.SetIterationTime(stepping / steps);
      }
    std::filesystem::remove_all(dir);
    state.counters["steps"]         = steps;
    state.counters["output_ms/run"] = 1e3 * output / state.iterations();
    state.counters["raw_stencil"]   = raw;
    state.counters["sharp_stencil"] = sharp;
    state.SetLabel(run_features[variant].first);
  }

  // The exact Lamb reference: a 1000-sample trace of the paper's patch load
  // (what every Lamb run computes per receiver for its error measures).
  void
  lamb_patch_trace(benchmark::State &state)
  {
    analytic::SurfaceLoad  load; // the paper's: l = 0.5, triangle, T = 2
    const analytic::Lamb3D lamb(analytic::Material{}, load);
    std::vector<double>    t(1000);
    for (int i = 0; i < 1000; ++i)
      t[i] = 8.0 * i / 999;
    for (auto _ : state)
      benchmark::DoNotOptimize(lamb.trace(2.0, 0.0, t).velocity_z.data());
  }
} // namespace

// Cube sides: 21, 46, 99 cells = 10,648, 103,823, 1,000,000 particles.
BENCHMARK(bench::roofline_benchmark)->Arg(1)->Arg(2)->Iterations(1);
BENCHMARK(lamb_patch_trace)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(sph_step, paper, std::string("paper"))
  ->Arg(21)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(sph_step, consistent, std::string("consistent"))
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK(sph_step_weak_form)
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK(sph_step_summation_by_parts)
  ->Arg(21)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK(sph_step_default)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK(sph_apply_default)
  ->Arg(24)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(assembled_apply, paper, std::string("paper"))
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(assembled_apply, consistent, std::string("consistent"))
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK(matrix_free_apply)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();

#define ELASTOSPH_SETUP(part)                                    \
  BENCHMARK_CAPTURE(part, paper, std::string("paper"))           \
    ->Arg(21)                                                    \
    ->Arg(46)                                                    \
    ->Arg(99)                                                    \
    ->Unit(benchmark::kMillisecond)                              \
    ->UseRealTime();                                             \
  BENCHMARK_CAPTURE(part, consistent, std::string("consistent")) \
    ->Arg(21)                                                    \
    ->Arg(46)                                                    \
    ->Unit(benchmark::kMillisecond)                              \
    ->UseRealTime()
ELASTOSPH_SETUP(setup_particles);
ELASTOSPH_SETUP(setup_neighbour_search);
ELASTOSPH_SETUP(setup_discretization);
ELASTOSPH_SETUP(setup_operator_assembly);
BENCHMARK_CAPTURE(setup_step_eigenvalue, paper, std::string("paper"))
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(setup_step_eigenvalue,
                  summation_by_parts,
                  std::string("summation by parts"))
  ->Arg(21)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
ELASTOSPH_SETUP(setup_smoothing_weights);
BENCHMARK_CAPTURE(setup_solver, paper, std::string("paper"))
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(setup_solver, consistent, std::string("consistent"))
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();

BENCHMARK_CAPTURE(feature_step, baseline, 0u)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(feature_step, transmitting, 1u)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(feature_step, filter, 2u)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
BENCHMARK_CAPTURE(feature_run, deconvolution_off, 0u)
  ->Arg(46)
  ->Iterations(3)
  ->Unit(benchmark::kMillisecond)
  ->UseManualTime();
BENCHMARK_CAPTURE(feature_run, deconvolution_on, 1u)
  ->Arg(46)
  ->Iterations(3)
  ->Unit(benchmark::kMillisecond)
  ->UseManualTime();
BENCHMARK_CAPTURE(feature_run, snapshots_off, 2u)
  ->Arg(46)
  ->Iterations(3)
  ->Unit(benchmark::kMillisecond)
  ->UseManualTime();
BENCHMARK_CAPTURE(feature_run, snapshots_between, 3u)
  ->Arg(46)
  ->Iterations(3)
  ->Unit(benchmark::kMillisecond)
  ->UseManualTime();

BENCHMARK_MAIN();
