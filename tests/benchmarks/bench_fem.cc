// One application of the FEM stiffness operator K u (FEMSolver's
// apply_operator()) for degrees 1, 2, 4 on boxes of about 1e5 and 1e6
// DoFs, matrix-free and assembled, against the roofline measured in this
// binary. Run: build/tests/benchmarks/elastosph_bench_fem (doc/benchmarks.md
// has the command and the measured table). One MPI rank, so one core: the
// counters are compared with the one-thread roofline.
#include <elastosph/fem/fem_solver.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>

#include <deal.II/base/mpi.h>

#include "roofline.h"
#include <benchmark/benchmark.h>

#include <sstream>

using namespace elastosph;

namespace
{
  // A free box of cells^3 unit cells with Q_p elements.
  Scene
  box(const unsigned int cells, const unsigned int degree)
  {
    std::ostringstream text;
    text << "set Methods = fem\n"
         << "subsection Geometry\n set Lower corner = 0, 0, 0\n"
         << " set Upper corner = " << cells << ", " << cells << ", " << cells
         << "\nend\nsubsection FEM\n set Polynomial degree = " << degree
         << "\n set Cell size = 1\nend\n"
         << "subsection SPH\n set Particle spacing = 1\nend\n"
         << "subsection Surface load\n set Boundary id = -1\nend\n"
         << "subsection Receivers\n set Points =\nend\n";
    return read_scene_from_string(text.str(), "bench_fem.prm");
  }

  // Couplings of one 1D node row: on m cells of degree p, two nodes couple
  // when they share a cell; summed over the m p + 1 nodes (interior
  // vertices 2p + 1, end vertices p + 1, cell-interior nodes p + 1).
  double
  couplings_1d(const double m, const double p)
  {
    return (m - 1) * (2 * p + 1) + 2 * (p + 1) + m * (p - 1) * (p + 1);
  }

  /*
   * Counts per DoF update (n_dofs = 3 (m p + 1)^3, m^3 cells):
   *
   * assembled (Trilinos CSR): bytes = the matrix's memory_consumption()
   *   (8 B value + index per nonzero, row offsets) / n_dofs + 16 B (read
   *   src, write dst once; the gathered src entries are assumed to be
   *   reused from cache); flops = 2 per nonzero. Nonzeros: tensor-product
   *   box, nodes couple iff they share a cell in every direction, all 3 x 3
   *   components: nnz = 9 couplings_1d^3 (this is the sparsity pattern
   *   deal.II builds, structural zeros included).
   *
   * matrix-free (FEEvaluation, Gauss-Lobatto points = nodes, so the
   *   evaluation is collocation: gradients only): bytes = MatrixFree's
   *   memory_consumption() (DoF indices, mapping data; an upper bound of
   *   what one pass reads) / n_dofs + 16 B (src, dst). Flops per cell with
   *   n = p + 1: 3 components x 3 directions of a 1D derivative, 2 n flops
   *   per point, evaluate and integrate: 36 n^4 (the naive count; deal.II's
   *   even-odd decomposition does about half of these multiplications),
   *   plus ~50 per quadrature point (Jacobian, stress, JxW) and 3 adds per
   *   DoF in the scatter: 53 n^3.
   */
  void
  fem_apply(benchmark::State &state, const FEMOperatorKind kind)
  {
    const unsigned int p = state.range(0), m = state.range(1);
    const Scene        scene = box(m, p);
    const Domain<3>    domain(scene);
    FEMOptions         options;
    options.write_output  = false;
    options.operator_kind = kind;
    options.lanczos_steps = 5; // the time step is not used here
    FEMSolver<3> solver(scene, domain, options);
    const double n_dofs = solver.summary().n_dofs;
    const double cells  = double(m) * m * m;
    const double n      = p + 1;
    solver.apply_operator(); // warm-up: first touch, ghost set-up
    const auto start = bench::Clock::now();
    for (auto _ : state)
      solver.apply_operator();
    const double seconds = bench::seconds_since(start);

    const double memory = solver.operator_memory();
    double       flops  = 0;
    if (kind == FEMOperatorKind::assembled)
      {
        const double c            = couplings_1d(m, p);
        const double nnz          = 9 * c * c * c;
        flops                     = 2 * nnz / n_dofs;
        state.counters["nnz/row"] = nnz / n_dofs;
      }
    else
      flops = (36 * n * n * n * n + 53 * n * n * n) * cells / n_dofs;
    bench::set_roofline_counters(state,
                                 seconds,
                                 n_dofs,
                                 memory / n_dofs + 16,
                                 flops,
                                 1);
    state.counters["DoFs"]           = n_dofs;
    state.counters["operator_B/DoF"] = memory / n_dofs;
  }
} // namespace

BENCHMARK(bench::roofline_benchmark)->Arg(1)->Iterations(1);
// (p, cells per side): 3 (m p + 1)^3 DoFs = 107,811 (m p = 32) and
// 985,527 (m p = 68).
BENCHMARK_CAPTURE(fem_apply, matrix_free, FEMOperatorKind::matrix_free)
  ->Args({1, 32})
  ->Args({2, 16})
  ->Args({4, 8})
  ->Args({1, 68})
  ->Args({2, 34})
  ->Args({4, 17})
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();
// The assembled Q4 matrix on 1e6 DoFs would need ~8 GB (648 nonzeros per
// row): left out.
BENCHMARK_CAPTURE(fem_apply, assembled, FEMOperatorKind::assembled)
  ->Args({1, 32})
  ->Args({2, 16})
  ->Args({4, 8})
  ->Args({1, 68})
  ->Args({2, 34})
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime();

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
