// The damping layer in front of the transmitting (Lysmer-Kuhlemeyer)
// boundary: its reflection at normal and 45-degree incidence against the
// bare dashpots, for the SPH default scheme and the FEM reference, its
// energy bookkeeping, and the messages for bad entries.
//
// Reflection set-up (2D, lambda = mu = rho = 1: c_p = sqrt 3, c_s = 1): the
// physical box is [-4.5, 8.5] x [0, 6] with the bottom y = 0 (id 2)
// transmitting and the other faces free. An explosive source, u(0) =
// grad phi with phi = exp(-|x - S|^2 / w^2), S = (0, 2.5), w = 0.3,
// v(0) = 0, sends a cylindrical P pulse (dominant wavelength about
// 4.4 w = 1.3). Receiver N = (0, 1) sees the bottom's reflection at normal
// incidence, receiver O = (5, 2.5) the one from (2.5, 0), at 45 degrees.
// A layer run extends the box by the layer width L below y = 0 (the layer
// belongs to the domain); the reference extends it by 4, so that nothing
// from its bottom returns before the windows close. Everything else is the
// same in all runs, so u - u_ref is what came back from below y = 0; the
// windows close before any second bounce (bottom and then a side or the
// top) arrives.
#include <elastosph/base/exceptions.h>
#include <elastosph/fem/fem_solver.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/io/receiver_series.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_solver.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

using namespace elastosph;

namespace
{
  void
  init_mpi()
  {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (initialized)
      return;
    static int                                      argc    = 1;
    static char                                     name[]  = "unit_tests";
    static char                                    *argv_[] = {name, nullptr};
    static char                                   **argv    = argv_;
    static dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  }

  /// A layer setting; width 0 is the bare dashpot.
  struct Layer
  {
    double width    = 0;
    double strength = 6;
    double power    = 2;
  };

  /// A 2D box scene with an explosive source and receivers.
  struct Setup
  {
    dealii::Point<2> lower, upper;
    std::string      transmitting;
    Layer            layer;
    dealii::Point<2> source;
    double           end_time;
    std::string      receivers;
    std::string      scheme = "consistent";
  };

  constexpr double pulse_width = 0.3;
  // Fixed steps (below the bounds of every box here, the layer's face
  // springs included: SPH 0.0170, FEM 0.0198 at a = 6), so that all runs of
  // a method step identically and u - u_ref holds no time-step difference.
  constexpr double sph_step = 0.015;
  constexpr double fem_step = 0.018;

  std::string
  output_dir()
  {
    return (std::filesystem::temp_directory_path() /
            ("elastosph_layer_" + std::to_string(::getpid())))
      .string();
  }

  Scene
  make_scene(const std::string &method, const Setup &setup)
  {
    std::ostringstream text;
    text << std::setprecision(17) << "set Dimension = 2\n"
         << "set Methods = " << method << "\n"
         << "subsection Geometry\n set Lower corner = " << setup.lower[0]
         << ", " << setup.lower[1] << "\n set Upper corner = " << setup.upper[0]
         << ", " << setup.upper[1] << "\nend\n"
         << "subsection SPH\n set Scheme = " << setup.scheme
         << "\n set Particle spacing = 0.1\n"
         << " set Smoothing length = 0.1\n set Deconvolution = false\nend\n"
         << "subsection FEM\n set Polynomial degree = 2\n"
         << " set Cell size = 0.1\nend\n"
         << "subsection Boundary conditions\n set Transmitting = "
         << setup.transmitting
         << "\n set Damping layer width = " << setup.layer.width
         << "\n set Damping layer strength = " << setup.layer.strength
         << "\n set Damping layer power = " << setup.layer.power << "\nend\n"
         << "subsection Surface load\n set Boundary id = -1\n"
         << " set Center = 0, 0\nend\n"
         << "subsection Time\n set End time = " << setup.end_time
         << "\n set Time step = " << (method == "sph" ? sph_step : fem_step)
         << "\nend\n"
         << "subsection Receivers\n set Points = " << setup.receivers
         << "\n set Interval = 0.01\nend\n"
         << "subsection Output\n set Directory = " << output_dir()
         << "\n set Energy interval = 10\n set Plot = false\nend\n";
    return read_scene_from_string(text.str(), "layer.prm");
  }

  // u(0) = grad exp(-|x - S|^2 / w^2): a pure P source.
  double
  initial_displacement(const dealii::Point<2> &source,
                       const dealii::Point<2> &x,
                       const unsigned int      c)
  {
    const auto r = x - source;
    return -2 * r[c] / (pulse_width * pulse_width) *
           std::exp(-r.norm_square() / (pulse_width * pulse_width));
  }

  /// Receiver series and energy terms of one run.
  struct RunResult
  {
    ReceiverSeries<2> traces{std::vector<dealii::Point<2>>()};
    /// max over t of |total - load_work + absorbed - E(0)| / E(0).
    double balance_drift = 0;
    /// absorbed / E(0) and (kinetic + strain) / E(0) at the end.
    double absorbed = 0, remaining = 0;
  };

  RunResult
  run_sph(const Setup &setup)
  {
    const Scene         scene = make_scene("sph", setup);
    const Domain<2>     domain(scene);
    SPHSolver<2>        solver(scene, domain);
    const auto         &x = solver.discretization().particles().position;
    const unsigned int  n = solver.discretization().n_particles();
    std::vector<double> u(2 * n), v(2 * n, 0.0);
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int c = 0; c < 2; ++c)
        u[2 * a + c] = initial_displacement(setup.source, x[a], c);
    solver.set_state(u, v);
    std::ostringstream log;
    solver.run(log);
    RunResult result;
    result.traces = solver.traces(false);
    const EnergySeries energy =
      EnergySeries::read_csv(output_dir() + "/sph/energy.csv");
    double e0 = -1;
    for (const auto &row : energy.rows())
      {
        if (e0 < 0)
          e0 = row.balance();
        result.balance_drift =
          std::max(result.balance_drift, std::abs(row.balance() - e0) / e0);
        result.absorbed  = row.absorbed / e0;
        result.remaining = row.total() / e0;
      }
    std::filesystem::remove_all(output_dir());
    return result;
  }

  RunResult
  run_fem(const Setup &setup)
  {
    init_mpi();
    const Scene     scene = make_scene("fem", setup);
    const Domain<2> domain(scene);
    FEMOptions      options;
    options.write_output = false;
    FEMSolver<2> solver(scene, domain, options);
    solver.set_initial_condition(
      [&](const dealii::Point<2> &x, const unsigned int c) {
        return initial_displacement(setup.source, x, c);
      },
      [](const dealii::Point<2> &, unsigned int) { return 0.; });
    std::ostringstream log;
    solver.run(log);
    RunResult   result;
    const auto &rows = solver.energies().rows();
    const auto  e0   = rows.front().balance();
    for (const auto &row : rows)
      result.balance_drift =
        std::max(result.balance_drift, std::abs(row.balance() - e0) / e0);
    result.absorbed  = rows.back().absorbed / e0;
    result.remaining = rows.back().total() / e0;
    result.traces    = solver.receivers();
    return result;
  }

  RunResult
  run(const std::string &method, const Setup &setup)
  {
    return method == "sph" ? run_sph(setup) : run_fem(setup);
  }

  /// The reflection scene with the transmitting face at y = @p bottom.
  Setup
  reflection_setup(const double bottom, const Layer &layer)
  {
    return {dealii::Point<2>(-4.5, bottom),
            dealii::Point<2>(8.5, 6),
            "2",
            layer,
            dealii::Point<2>(0, 2.5),
            7.2,
            "0, 1; 5, 2.5"};
  }

  // The reference: nothing from its bottom reaches N before t = 6.6 or O
  // before 8.0.
  constexpr double reference_bottom = -4;

  /// Reflection at receivers N (normal) and O (45 degrees).
  struct Reflection
  {
    double normal  = 0;
    double oblique = 0;
  };

  // max |u - u_ref| over the reflection window [t0, t1] of receiver r,
  // relative to the peak |u_ref| of the direct wave (t < t0).
  double
  reflection(const ReceiverSeries<2> &run,
             const ReceiverSeries<2> &ref,
             const unsigned int       r,
             const double             t0,
             const double             t1)
  {
    const auto &t = ref.times();
    EXPECT_EQ(run.n_times(), ref.n_times());
    double diff = 0, direct = 0;
    for (unsigned int k = 0; k < t.size() && k < run.n_times(); ++k)
      {
        const auto u = run.displacement(r, k), u_ref = ref.displacement(r, k);
        if (t[k] < t0)
          direct = std::max(direct, u_ref.norm());
        else if (t[k] <= t1)
          diff = std::max(diff, (u - u_ref).norm());
      }
    return diff / direct;
  }

  // The windows. At N the direct pulse passes at t = 0.87 (distance 1.5),
  // the P wave reflected at y = 0 at 2.02 (3.5), the one from the face of
  // a layer of width L at (3.5 + 2 L) / c_p (4.33 for L = 2); the first
  // second bounce (left side, then bottom) arrives at 5.6. At O: direct
  // 2.89 (5), reflected at y = 0: P 4.08 (7.07), converted to S 5.40; from
  // the face of a 2-wide layer: P 5.94, S 8.0 (after the window, through
  // the layer twice as S); first second bounce 7.5 (top, then bottom).
  Reflection
  reflections(const ReceiverSeries<2> &run, const ReceiverSeries<2> &ref)
  {
    return {reflection(run, ref, 0, 1.5, 4.9),
            reflection(run, ref, 1, 3.55, 7.0)};
  }

  std::string
  describe(const Layer &layer)
  {
    std::ostringstream s;
    if (layer.width == 0)
      s << "dashpot only";
    else
      s << "L = " << layer.width << ", a = " << layer.strength
        << ", p = " << layer.power;
    return s.str();
  }

  /// Reflections of the bare dashpot and of @p layer for @p method.
  std::pair<Reflection, Reflection>
  compare(const std::string &method,
          const Layer       &layer,
          const std::string &scheme = "consistent")
  {
    const auto t_start = std::chrono::steady_clock::now();
    const auto setup   = [&](const double bottom, const Layer &l) {
      Setup s  = reflection_setup(bottom, l);
      s.scheme = scheme;
      return s;
    };
    const RunResult ref  = run(method, setup(reference_bottom, {}));
    const RunResult bare = run(method, setup(0, {}));
    const RunResult damp = run(method, setup(-layer.width, layer));
    const auto      r0   = reflections(bare.traces, ref.traces);
    const auto      r1   = reflections(damp.traces, ref.traces);
    std::cout << "[measured] " << method << " (" << scheme
              << "): reflection normal / 45 deg: dashpot only " << r0.normal
              << " / " << r0.oblique << "; " << describe(layer) << ": "
              << r1.normal << " / " << r1.oblique << " ("
              << std::chrono::duration<double>(
                   std::chrono::steady_clock::now() - t_start)
                   .count()
              << " s)\n";
    return {r0, r1};
  }
} // namespace

// SPH, Scheme = consistent, spacing = h = 0.1 (13 particles
// per dominant P wavelength), the default layer (a = 6, p = 2) of width
// 1.5, a bit more than one dominant P wavelength. Measured (doc/theory.md):
// 0.214 -> 0.017 at normal incidence, 0.095 -> 0.018 at 45 degrees.
TEST(DampingLayer, SPHReflectionAtNormalAnd45Degrees)
{
  const auto [bare, layer] = compare("sph", {1.5, 6, 2});
  EXPECT_LT(layer.normal, bare.normal / 8);
  EXPECT_LT(layer.oblique, bare.oblique / 4);
  // Absolute: the layer reflects at most 3 % (the measure sees the bare
  // dashpots' reflection, the positive control).
  EXPECT_LT(layer.normal, 0.03);
  EXPECT_LT(layer.oblique, 0.03);
  EXPECT_GT(bare.normal, 0.1);
}

// The default scheme (summation by parts) on the same lattice, with its
// nodal dashpots and the same default layer (L = 1.5, a = 6, p = 2), both
// orders (fourth-order time). Measured: the bare dashpots reflect 0.021
// (order 4) / 0.049 (order 6) at normal incidence, 4x-10x less than the
// consistent scheme's, and 0.111 / 0.099 at 45 degrees; the layer gives
// 0.0076 / 0.0083 and 0.0148 / 0.0152.
TEST(DampingLayer, SummationByPartsReflectionAtNormalAnd45Degrees)
{
  for (const char *order : {"4", "6"})
    {
      const auto [bare, layer] =
        compare("sph",
                {1.5, 6, 2},
                std::string("summation by parts\n set Summation by parts "
                            "order = ") +
                  order);
      EXPECT_LT(bare.normal, 0.06) << order;
      EXPECT_LT(layer.normal, 0.012) << order;
      EXPECT_LT(layer.normal, bare.normal / 2) << order;
      EXPECT_LT(layer.oblique, bare.oblique / 5) << order;
    }
}

// FEM, Q2 on cells of 0.1: its bare dashpots reflect little at normal
// incidence (0.009) and much at 45 degrees (0.108, mostly converted to S),
// so a gentler layer pays there: L = 2, a = 3 gives 0.0030 and 0.0080.
TEST(DampingLayer, FEMReflectionAtNormalAnd45Degrees)
{
  const auto [bare, layer] = compare("fem", {2, 3, 2});
  EXPECT_LT(layer.normal, bare.normal / 2);
  EXPECT_LT(layer.oblique, bare.oblique / 8);
  EXPECT_LT(layer.normal, 0.005);
  EXPECT_LT(layer.oblique, 0.012);
  EXPECT_GT(bare.oblique, 0.05);
}

// A closed box [-3, 3]^2, every face transmitting, a layer of width 1, the
// source in the middle: the layer's dissipation is counted as absorbed
// energy, so the balance total - work + absorbed stays E(0): to round-off
// with the FEM's and the symmetric SPH schemes' (weak form, summation by
// parts) discrete invariants, with or without the layer (measured 5e-15 for
// SPH; before session 14 SPH wrote the energy at t_n itself: 1-2 %). The
// consistent scheme's own balance error is large near transmitting faces
// (measured drift 0.40 with the bare dashpots: -1/2 u.Lu of its
// non-symmetric boundary rows is not a conserved energy) and small when the
// layer takes the energy out before the faces (0.016). With SPH the layer
// leaves far less energy in the box than the dashpots alone.
TEST(DampingLayer, AbsorbedEnergyClosesTheBalance)
{
  for (const std::string method :
       {"sph", "sph weak form", "sph summation by parts", "fem"})
    {
      RunResult results[2];
      for (const bool with_layer : {false, true})
        results[with_layer] =
          run(method.substr(0, 3),
              {dealii::Point<2>(-3, -3),
               dealii::Point<2>(3, 3),
               "0, 1, 2, 3",
               {with_layer ? 1.0 : 0.0, 6, 2},
               dealii::Point<2>(0, 0),
               4,
               "0, 0",
               method == "sph weak form"            ? "weak form"
               : method == "sph summation by parts" ? "summation by parts"
                                                    : "consistent"});
      const auto &bare = results[0], &layer = results[1];
      std::cout << "[measured] " << method
                << ", transmitting box: energy balance drift "
                << bare.balance_drift << " (dashpots) / " << layer.balance_drift
                << " (with layer); absorbed " << bare.absorbed << " / "
                << layer.absorbed << ", left in the box " << bare.remaining
                << " / " << layer.remaining << " of E(0) at t = 4\n";
      EXPECT_LT(layer.balance_drift, method == "sph" ? 0.05 : 1e-10);
      if (method != "sph")
        {
          EXPECT_LT(bare.balance_drift, 1e-10);
        }
      // The FEM's dashpots leave little (2e-4 of E(0)) either way; the
      // symmetric SPH schemes' nodal dashpots 0.02-0.17.
      if (method != "fem")
        {
          EXPECT_LT(layer.remaining, bare.remaining / 3);
        }
    }
}

// The layer's face springs are explicit and outside the fourth-order
// step's modified operator, so they do not get its sqrt(3): the step is
// bounded by leapfrog's condition on A - dt^2/12 A^2 + S (doc/theory.md,
// section 6). On the default 2D Lamb box at spacing 0.5 with a layer of 1.5
// (the springs' bound about half the operator's eigenvalue) a run at that
// bound stays bounded over 40 time units, while 0.9 of the old bound (2
// sqrt(3) / sqrt(lambda + sigma), 1.6x larger) grows at the bottom
// corners within them. The load is a long pulse, so that the pulse's step
// cap does not hide the bound.
TEST(DampingLayer, FourthOrderStepWithSprings)
{
  const auto scene_text = [](const std::string &time) {
    return "set Dimension = 2\n"
           "subsection SPH\n set Particle spacing = 0.5\n"
           " set Smoothing length = 0.5\nend\n"
           "subsection Boundary conditions\n set Free = 3\n"
           " set Transmitting = 0, 1, 2\n set Damping layer width = 1.5\n"
           "end\n"
           "subsection Surface load\n set Time function = c6 bump\n"
           " set Pulse duration = 40\nend\n"
           "subsection Time\n set End time = 40\n" +
           time +
           "end\n"
           "subsection Receivers\n set Interval = 0\nend\n"
           "subsection Output\n set Directory = " +
           output_dir() + "\n set Plot = false\nend\n";
  };
  const Scene at_bound =
    read_scene_from_string(scene_text(" set Safety factor = 1\n"),
                           "springs.prm");
  const Domain<2> domain(at_bound);
  SPHSolver<2>    solver(at_bound, domain);
  const double    old_bound =
    2 * std::sqrt(3.0) / std::sqrt(solver.largest_eigenvalue());
  std::cout << "[measured] bound " << solver.time_step_bound()
            << ", the old one " << old_bound << "\n";
  EXPECT_LT(solver.time_step_bound(), 0.75 * old_bound);
  std::ostringstream log;
  EXPECT_NO_THROW(solver.run(log)) << log.str();

  std::ostringstream old_step;
  old_step << std::setprecision(17) << " set Time step = " << 0.9 * old_bound
           << "\n set Force time step = true\n";
  const Scene too_large =
    read_scene_from_string(scene_text(old_step.str()), "springs_old.prm");
  SPHSolver<2> unstable(too_large, domain);
  EXPECT_THROW(unstable.run(log), InstabilityError);
  std::filesystem::remove_all(output_dir());
}

// The table of doc/theory.md: widths, strengths and powers for both
// methods. Minutes; skipped by scripts/test.sh (run it with
// --gtest_filter=DampingLayerSlow.*).
TEST(DampingLayerSlow, ReflectionTable)
{
  std::vector<Layer> layers = {{0, 6, 2}};
  for (const double L : {0.5, 1.0, 1.5, 2.0})
    for (const double a : {1.5, 3.0, 6.0, 12.0})
      for (const double p : {1.0, 2.0, 3.0})
        layers.push_back({L, a, p});
  for (const std::string method : {"sph", "fem"})
    {
      const RunResult ref = run(method, reflection_setup(reference_bottom, {}));
      double          bare_normal = 0, bare_oblique = 0;
      double          best_normal = 1e300, best_oblique = 1e300;
      for (const auto &layer : layers)
        {
          const auto r = run(method, reflection_setup(-layer.width, layer));
          const auto c = reflections(r.traces, ref.traces);
          std::cout << "| " << method << " | " << describe(layer) << " | "
                    << std::setprecision(2) << c.normal << " | " << c.oblique
                    << " |" << std::endl;
          if (layer.width == 0)
            {
              bare_normal  = c.normal;
              bare_oblique = c.oblique;
            }
          else
            {
              best_normal  = std::min(best_normal, c.normal);
              best_oblique = std::min(best_oblique, c.oblique);
            }
        }
      // What the table is for: some layer beats the bare dashpot at both
      // incidences, for both methods (doc/theory.md, section 5).
      EXPECT_LT(best_normal, bare_normal) << method;
      EXPECT_LT(best_oblique, 0.5 * bare_oblique) << method;
    }
}

namespace
{
  // The message of the InputError that @p lines (added to a valid 2D box
  // scene [0, 4] x [0, 2]) raise; empty when none.
  std::string
  error_of(const std::string &lines)
  {
    const std::string text =
      "set Dimension = 2\n"
      "subsection Geometry\n set Lower corner = 0, 0\n"
      " set Upper corner = 4, 2\nend\n"
      "subsection Surface load\n set Boundary id = 3\n set Center = 2, 2\n"
      "end\n"
      "subsection Receivers\n set Points = 2, 2\nend\n" +
      lines;
    try
      {
        read_scene_from_string(text, "bad.prm");
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  void
  expect_error(const std::string &lines, const std::vector<std::string> &words)
  {
    const std::string message = error_of(lines);
    EXPECT_FALSE(message.empty()) << "no error for: " << lines;
    for (const auto &w : words)
      EXPECT_NE(message.find(w), std::string::npos)
        << "'" << w << "' missing in: " << message;
  }
} // namespace

TEST(DampingLayer, BadEntriesNameTheEntry)
{
  const std::string bc = "subsection Boundary conditions\n";
  EXPECT_EQ(error_of(bc + " set Transmitting = 0, 1, 2\n"
                          " set Damping layer width = 0.5\nend\n"),
            "");
  // Wider than the box (one transmitting face along y, side 2).
  expect_error(bc + " set Transmitting = 2\n set Damping layer width = 2.5\n"
                    "end\n",
               {"bad.prm:",
                "Damping layer width",
                "2.5",
                "along y",
                "below 2",
                "Enlarge the box"});
  // Two transmitting faces along x (side 4): less than half of it.
  expect_error(bc + " set Transmitting = 0, 1\n set Damping layer width = 2\n"
                    "end\n",
               {"Damping layer width", "along x", "below half", "(2)"});
  expect_error(bc + " set Damping layer width = 0.5\nend\n",
               {"Damping layer width", "0.5", "Transmitting"});
  expect_error(bc + " set Transmitting = 2\n set Damping layer width = -1\n"
                    "end\n",
               {"Damping layer width", "-1", "allowed: a number >= 0."});
  expect_error(bc + " set Transmitting = 2\n set Damping layer width = 0.5\n"
                    " set Damping layer strength = 0\nend\n",
               {"Damping layer strength", "> 0", "0.5"});
  expect_error(bc + " set Transmitting = 2\n set Damping layer power = 11\n"
                    "end\n",
               {"Damping layer power",
                "11",
                "allowed: a number from 0 to 10."});
  expect_error(bc + " set Transmitting = 2\n set Damping layer width = 0.5\n"
                    "end\nsubsection Geometry\n set Shape = gmsh\n"
                    " set Mesh file = " ELASTOSPH_TEST_DATA "/small_box.msh\n"
                    "end\n",
               {"Damping layer width", "Shape = box"});
}
