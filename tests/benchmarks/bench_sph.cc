// SPH cost per step and set-up cost against N, next to a STREAM triad in
// the same binary. Run: build/tests/benchmarks/elastosph_bench_sph
// (doc/benchmarks.md has the command and the measured table).
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/sph_solver.h>

#include <benchmark/benchmark.h>

#include <memory>
#include <sstream>

using namespace elastosph;

namespace
{
  // A free cube of cells^3 cells at spacing 1 (N = (cells + 1)^3).
  Scene
  cube(const unsigned int cells, const std::string &scheme)
  {
    std::ostringstream text;
    text << "subsection Geometry\n set Lower corner = 0, 0, 0\n"
         << " set Upper corner = " << cells << ", " << cells << ", " << cells
         << "\nend\nsubsection Surface load\n set Boundary id = -1\nend\n"
         << "subsection Receivers\n set Points =\nend\n"
         << "subsection SPH\n set Scheme = " << scheme
         << "\n set Particle spacing = 1\n set Smoothing length = 1\n"
         << (scheme == "paper" ? " set Virtual layers = 0\n" : "")
         << " set Filter coefficient = 0\nend\n";
    return read_scene_from_string(text.str(), "bench.prm");
  }

  void
  stream_triad(benchmark::State &state)
  {
    const std::size_t   n = 1 << 24;
    std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
    for (auto _ : state)
      {
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i)
          a[i] = b[i] + 3.0 * c[i];
        benchmark::DoNotOptimize(a.data());
      }
    state.counters["GB/s"] =
      benchmark::Counter(3.0 * n * sizeof(double) * state.iterations(),
                         benchmark::Counter::kIsRate);
  }

  // One time step (operator application, update) per iteration.
  void
  sph_step(benchmark::State &state, const std::string &scheme)
  {
    const unsigned int  cells = state.range(0);
    const Scene         scene = cube(cells, scheme);
    const Domain<3>     domain(scene);
    SPHSolver<3>        solver(scene, domain);
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(3 * n, 0.0), v(3 * n, 0.0);
    for (unsigned int i = 0; i < u.size(); ++i)
      u[i] = 1e-3 * std::sin(0.1 * i);
    solver.set_state(u, v);
    for (auto _ : state)
      solver.advance(false);
    const auto  &M              = solver.spatial_operator().block_matrix();
    const double bytes          = M.memory_consumption() + 8.0 * 3 * n * 6;
    state.counters["particles"] = n;
    state.counters["Mparticle-steps/s"] =
      benchmark::Counter(1e-6 * n * state.iterations(),
                         benchmark::Counter::kIsRate);
    state.counters["GB/s"] = benchmark::Counter(bytes * state.iterations(),
                                                benchmark::Counter::kIsRate);
    state.counters["blocks/row"] = double(M.n_blocks()) / n;
  }

  // One time step of the classic weak form (Scheme = weak form): matrix-free,
  // two neighbour passes per operator application.
  void
  sph_step_weak_form(benchmark::State &state)
  {
    const unsigned int  cells = state.range(0);
    const Scene         scene = cube(cells, "weak form");
    const Domain<3>     domain(scene);
    SPHSolver<3>        solver(scene, domain);
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(3 * n, 0.0), v(3 * n, 0.0);
    for (unsigned int i = 0; i < u.size(); ++i)
      u[i] = 1e-3 * std::sin(0.1 * i);
    solver.set_state(u, v);
    for (auto _ : state)
      solver.advance(false);
    const auto  &op    = solver.spatial_operator();
    const double pairs = op.col().size();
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

  // The alternative representation: the paper's operator applied without
  // storing it, recomputing K (and Gamma) from the cached neighbour lists
  // every application. Compared with sph_step's assembled product.
  void
  matrix_free_apply(benchmark::State &state)
  {
    const unsigned int                cells = state.range(0);
    const Scene                       scene = cube(cells, "paper");
    const Domain<3>                   domain(scene);
    const SPHDiscretization<3>        disc(scene.sph,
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
    for (auto _ : state)
      {
        apply();
        benchmark::DoNotOptimize(Lu.data());
      }
    state.counters["max_diff_to_assembled"] = err;
    state.counters["Mparticle-applies/s"] =
      benchmark::Counter(1e-6 * n * state.iterations(),
                         benchmark::Counter::kIsRate);
  }

  void
  assembled_apply(benchmark::State &state)
  {
    const unsigned int         cells = state.range(0);
    const Scene                scene = cube(cells, "paper");
    const Domain<3>            domain(scene);
    const SPHDiscretization<3> disc(scene.sph,
                                    domain,
                                    generate_particles(scene, domain));
    const VeryWeakOperator<3>  op(disc, scene.material);
    std::vector<double>        u(3 * disc.n_particles(), 1.0), Lu(u.size());
    for (auto _ : state)
      {
        op.vmult(Lu, u);
        benchmark::DoNotOptimize(Lu.data());
      }
    state.counters["Mparticle-applies/s"] =
      benchmark::Counter(1e-6 * disc.n_particles() * state.iterations(),
                         benchmark::Counter::kIsRate);
  }

  void
  neighbour_search(benchmark::State &state)
  {
    const unsigned int cells = state.range(0);
    const Scene        scene = cube(cells, "paper");
    const Domain<3>    domain(scene);
    const auto         particles = generate_particles(scene, domain);
    for (auto _ : state)
      {
        NeighborList list;
        list.build(particles.position, particles.n_real(), 2.0);
        benchmark::DoNotOptimize(list.index.data());
      }
    state.counters["particles"] = particles.n_real();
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

BENCHMARK(lamb_patch_trace)->Unit(benchmark::kMillisecond);
BENCHMARK(stream_triad)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(sph_step, paper, std::string("paper"))
  ->Arg(21)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(sph_step, consistent, std::string("consistent"))
  ->Arg(21)
  ->Arg(46)
  ->Unit(benchmark::kMillisecond);
BENCHMARK(sph_step_weak_form)->Arg(21)->Arg(46)->Unit(benchmark::kMillisecond);
BENCHMARK(assembled_apply)->Arg(46)->Unit(benchmark::kMillisecond);
BENCHMARK(matrix_free_apply)->Arg(46)->Unit(benchmark::kMillisecond);
BENCHMARK(neighbour_search)
  ->Arg(21)
  ->Arg(46)
  ->Arg(99)
  ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
