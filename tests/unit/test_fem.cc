// The FEM reference solver: convergence against an exact plane-wave
// solution, the absorbing boundary, energy and stability, exact load
// integration, outputs, rank-count invariance (run by ctest under mpirun)
// and the Lamb problem against the analytic solution.
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/fem/fem_solver.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/io/receiver_series.h>
#include <elastosph/io/surface_samples.h>
#include <elastosph/scene/scene.h>

#include <deal.II/base/hdf5.h>
#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

using namespace elastosph;

namespace
{
  // The unit tests run without mpirun: start MPI once, on first use.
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

  std::string
  number(const double x)
  {
    std::ostringstream s;
    s << std::setprecision(std::numeric_limits<double>::max_digits10) << x;
    return s.str();
  }

  std::string
  temp_dir(const std::string &name)
  {
    return (std::filesystem::temp_directory_path() /
            ("elastosph_fem_" + name + "_" + std::to_string(::getpid())))
      .string();
  }

  // A 2D box scene with FEM only; @p extra is appended (later sets win).
  std::string
  box_2d(const double       lx,
         const double       ly,
         const unsigned int degree,
         const double       cell_size,
         const std::string &extra = "")
  {
    return "set Dimension = 2\n"
           "set Methods = fem\n"
           "subsection Geometry\n"
           "  set Lower corner = 0, 0\n"
           "  set Upper corner = " +
           number(lx) + ", " + number(ly) +
           "\n"
           "end\n"
           "subsection FEM\n"
           "  set Polynomial degree = " +
           std::to_string(degree) +
           "\n"
           "  set Cell size = " +
           number(cell_size) +
           "\n"
           "end\n"
           "subsection Surface load\n"
           "  set Boundary id = -1\n"
           "  set Center = 0, 0\n"
           "end\n"
           "subsection Receivers\n"
           "  set Points =\n"
           "end\n"
           "subsection Output\n"
           "  set Directory = " +
           temp_dir("out") +
           "\n"
           "  set Energy interval = 10\n"
           "end\n" +
           extra;
  }

  FEMOptions
  quiet(const FEMOperatorKind kind = FEMOperatorKind::matrix_free)
  {
    FEMOptions o;
    o.write_output  = false;
    o.operator_kind = kind;
    return o;
  }

  // A P and an S plane wave along k = |k| (cos 30, sin 30), one wavelength
  // per unit length: u = a k^ sin(k.x - w_p t) + b k^perp sin(k.x - w_s t).
  struct PlaneWaves
  {
    double lambda = 1, mu = 1, rho = 1;
    double k = 2 * M_PI, a = 1.0, b = 0.7;
    double nx = std::cos(M_PI / 6), ny = std::sin(M_PI / 6);
    double wp = k * std::sqrt((lambda + 2 * mu) / rho);
    double ws = k * std::sqrt(mu / rho);

    double
    value(const dealii::Point<2> &x,
          const unsigned int      c,
          const double            t,
          const bool              velocity = false) const
    {
      const double phase = k * (nx * x[0] + ny * x[1]);
      const double p     = velocity ? -a * wp * std::cos(phase - wp * t)
                                    : a * std::sin(phase - wp * t);
      const double s     = velocity ? -b * ws * std::cos(phase - ws * t)
                                    : b * std::sin(phase - ws * t);
      return c == 0 ? p * nx - s * ny : p * ny + s * nx;
    }

    // muparser expressions: displacement and the traction on y = const
    // faces with outward normal (0, 1).
    std::string
    displacement_expression() const
    {
      const std::string ph = number(k * nx) + "*x+" + number(k * ny) + "*y";
      const std::string P = number(a) + "*sin(" + ph + "-" + number(wp) + "*t)";
      const std::string S = number(b) + "*sin(" + ph + "-" + number(ws) + "*t)";
      return number(nx) + "*" + P + "-" + number(ny) + "*" + S + "; " +
             number(ny) + "*" + P + "+" + number(nx) + "*" + S;
    }
    std::string
    traction_expression() const
    {
      // sigma_P = a k cos(phi) (lambda I + 2 mu n n),
      // sigma_S = mu b k cos(psi) (m n + n m), m = (-ny, nx).
      const std::string ph = number(k * nx) + "*x+" + number(k * ny) + "*y";
      const std::string cP = "cos(" + ph + "-" + number(wp) + "*t)";
      const std::string cS = "cos(" + ph + "-" + number(ws) + "*t)";
      const double      mx = -ny, my = nx;
      const double      Px = a * k * 2 * mu * nx * ny;
      const double      Py = a * k * (lambda + 2 * mu * ny * ny);
      const double      Sx = mu * b * k * (mx * ny + nx * my);
      const double      Sy = mu * b * k * 2 * my * ny;
      return number(Px) + "*" + cP + "+" + number(Sx) + "*" + cS + "; " +
             number(Py) + "*" + cP + "+" + number(Sy) + "*" + cS;
    }
  };

  // The scene's Material section for @p w's constants.
  std::string
  material(const PlaneWaves &w)
  {
    return "subsection Material\n set Density = " + number(w.rho) +
           "\n set Lame lambda = " + number(w.lambda) +
           "\n set Lame mu = " + number(w.mu) + "\nend\n";
  }

  // L2 error at t = 0.2 of the FEM run of @p w on [0, 1]^2 with
  // Dirichlet (exact values) on three sides and the exact traction on the
  // fourth, Q@p degree on cells of @p h, time step @p dt.
  double
  plane_wave_error(const PlaneWaves  &w,
                   const unsigned int degree,
                   const double       h,
                   const double       dt)
  {
    const std::string text  = box_2d(1,
                                    1,
                                    degree,
                                    h,
                                    material(w) +
                                      "subsection Boundary conditions\n"
                                       "  set Fixed = 0, 1, 2\n"
                                       "  set Fixed displacement = " +
                                      w.displacement_expression() +
                                      "\n"
                                       "end\n"
                                       "subsection Traction\n"
                                       "  set Boundary ids = 3\n"
                                       "  set Expression = " +
                                      w.traction_expression() +
                                      "\n"
                                       "end\n"
                                       "subsection Time\n"
                                       "  set End time = 0.2\n"
                                       "  set Time step = " +
                                      number(dt) +
                                      "\n"
                                       "end\n");
    const Scene       scene = read_scene_from_string(text, "plane_wave");
    const Domain<2>   domain(scene);
    FEMSolver<2>      solver(scene, domain, quiet());
    solver.set_initial_condition(
      [&](const dealii::Point<2> &x, unsigned int c) {
        return w.value(x, c, 0.);
      },
      [&](const dealii::Point<2> &x, unsigned int c) {
        return w.value(x, c, 0., true);
      });
    std::ostringstream log;
    solver.run(log);
    const double t = solver.current_time();
    return solver.displacement_l2_error(
      [&](const dealii::Point<2> &x, unsigned int c) {
        return w.value(x, c, t);
      });
  }

  // L2 errors of @p w at Q@p p on the cell sizes @p hs (halving), printed
  // with the observed orders; returns the order between the last two.
  double
  observed_order(const PlaneWaves          &w,
                 const unsigned int         p,
                 const std::vector<double> &hs,
                 const double               dt)
  {
    std::vector<double> errors;
    for (const double h : hs)
      errors.push_back(plane_wave_error(w, p, h, dt));
    std::cout << "FEM convergence Q" << p << ", rho " << w.rho << ", lambda "
              << w.lambda << ", mu " << w.mu << ", dt " << dt
              << ": h, L2 error, order\n";
    for (unsigned int i = 0; i < errors.size(); ++i)
      {
        std::cout << "  " << std::setw(8) << hs[i] << "  " << std::setw(12)
                  << errors[i];
        if (i > 0)
          std::cout << "  " << std::log2(errors[i - 1] / errors[i]);
        std::cout << "\n";
      }
    return std::log2(errors[errors.size() - 2] / errors.back());
  }
} // namespace

// Observed L2 order on h = 1/4, 1/8, 1/16 with Dirichlet (exact values) on
// three sides and the exact traction on the fourth; dt = 2.5e-4 keeps the
// O(dt^2) error below the spatial one. Also for a material with rho, lambda
// and mu all != 1 (c_p = 1.20, c_s = 0.55): a solver that dropped rho or
// mixed up the moduli would be O(1) off the exact wave by t = 0.2.
TEST(FEMConvergence, PlaneWavesOrderIsPPlusOne)
{
  init_mpi();
  for (const PlaneWaves &w : {PlaneWaves(), PlaneWaves{1.9, 0.7, 2.3}})
    for (const unsigned int p : {1u, 2u})
      {
        const double order =
          observed_order(w, p, {0.25, 0.125, 0.0625}, 2.5e-4);
        EXPECT_GT(order, p + 1 - 0.25) << "Q" << p << ", rho " << w.rho;
        EXPECT_LT(order, p + 1 + 0.5) << "Q" << p << ", rho " << w.rho;
      }
}

// Degrees 3-6 on coarser meshes, with steps that leave the spatial error
// dominant on the finest mesh: runs at a quarter of the step (Q3, Q4) or
// four times it (Q5, Q6) put the O(dt^2) part at < 0.2 % (Q3, Q4), 6 % (Q5)
// and 1 % (Q6) of it. Q6 stops at h = 1/4 (error 1.7e-7), below which the
// time error of any affordable step would dominate.
TEST(FEMConvergence, HighDegreesOrderIsPPlusOne)
{
  init_mpi();
  const PlaneWaves w;
  struct Case
  {
    unsigned int        p;
    std::vector<double> hs;
    double              dt;
  };
  for (const Case &c : {Case{3, {0.5, 0.25, 0.125}, 1e-4},
                        Case{4, {0.5, 0.25, 0.125}, 1e-4},
                        Case{5, {0.5, 0.25, 0.125}, 2.5e-5},
                        Case{6, {0.5, 0.25}, 2.5e-5}})
    EXPECT_GE(observed_order(w, c.p, c.hs, c.dt), c.p + 1 - 0.5) << "Q" << c.p;
}

namespace
{
  // A plane pulse (Gaussian in u, width w) travelling in -y through a wide
  // 2D box whose faces are all transmitting, recorded in the middle above
  // the bottom y = 0. The reflection is the difference to the same run on a
  // box extended 3 deeper (no reflection within the time window; the side
  // faces act later than the window ends). Returns max |v - v_ref| /
  // max |v_ref|.
  double
  reflection(const bool p_wave, const unsigned int degree, const double h)
  {
    const double H = 2, y0 = 1.2, yr = 0.8, width = 0.15;
    const double c        = p_wave ? std::sqrt(3.) : 1.;
    const double end_time = (y0 + yr + 0.6) / c;
    // Wide enough that nothing from the side faces (at most c_p) reaches
    // the receiver before the end.
    const double       W = 2 * std::ceil(std::sqrt(3.) * end_time + 0.5);
    const unsigned int component = p_wave ? 1 : 0;
    const auto         g         = [=](const double s) {
      return std::exp(-s * s / (width * width));
    };
    std::vector<double> traces[2];
    for (const double bottom : {0., -3.})
      {
        const std::string text =
          box_2d(W,
                 H,
                 degree,
                 h,
                 "subsection Geometry\n  set Lower corner = 0, " +
                   number(bottom) +
                   "\nend\n"
                   "subsection Boundary conditions\n"
                   "  set Transmitting = 0, 1, 2, 3\n"
                   "end\n"
                   "subsection Receivers\n"
                   "  set Points = " +
                   number(W / 2) + ", " + number(yr) +
                   "\n"
                   "  set Interval = 0.01\n"
                   "end\n"
                   "subsection Time\n"
                   "  set End time = " +
                   number(end_time) +
                   "\n"
                   "end\n");
        const Scene     scene = read_scene_from_string(text, "absorbing");
        const Domain<2> domain(scene);
        FEMSolver<2>    solver(scene, domain, quiet());
        // u = g(y - y0 + c t) e_component moves towards -y.
        solver.set_initial_condition(
          [=](const dealii::Point<2> &x, unsigned int comp) {
            return comp == component ? g(x[1] - y0) : 0.;
          },
          [=](const dealii::Point<2> &x, unsigned int comp) {
            const double s = x[1] - y0;
            return comp == component ? c * (-2 * s / (width * width)) * g(s)
                                     : 0.;
          });
        std::ostringstream log;
        solver.run(log);
        traces[bottom < 0] = solver.receivers().velocity_trace(0, component);
      }
    double reflected = 0, incident = 0;
    for (unsigned int k = 0; k < traces[0].size(); ++k)
      {
        reflected = std::max(reflected, std::fabs(traces[0][k] - traces[1][k]));
        incident  = std::max(incident, std::fabs(traces[1][k]));
      }
    return reflected / incident;
  }
} // namespace

// Lysmer-Kuhlemeyer dashpots are exact for normal incidence in the
// continuum; the discrete reflection is small and falls with h.
TEST(FEMAbsorbing, NormalIncidenceReflection)
{
  init_mpi();
  // Q2, h = 0.1 and 0.05 (about 13 and 27 nodes per dominant wavelength).
  const double rp[2] = {reflection(true, 2, 0.1), reflection(true, 2, 0.05)};
  const double rs[2] = {reflection(false, 2, 0.1), reflection(false, 2, 0.05)};
  std::cout << "FEM absorbing boundary, normal incidence, Q2, Gaussian "
               "width 0.15, reflected/incident max |v|:\n  h = 0.1:  P "
            << rp[0] << ", S " << rs[0] << "\n  h = 0.05: P " << rp[1] << ", S "
            << rs[1] << "\n";
  EXPECT_LT(rp[0], 0.03);
  EXPECT_LT(rs[0], 0.02);
  EXPECT_LT(rp[1], 0.005);
  EXPECT_LT(rs[1], 0.0025);
}

namespace
{
  // Displacement at t = 0.5 of receiver (0.3, 0.7), component 0, of a box
  // with dashpots on every face, starting undeformed with a smooth
  // velocity, time step @p dt.
  double
  damped_box_end_displacement(const double dt)
  {
    const Scene scene =
      read_scene_from_string(box_2d(1,
                                    1,
                                    2,
                                    0.25,
                                    "subsection Boundary conditions\n"
                                    "  set Transmitting = 0, 1, 2, 3\n"
                                    "end\n"
                                    "subsection Receivers\n"
                                    "  set Points = 0.3, 0.7\n"
                                    "  set Interval = 0\n"
                                    "end\n"
                                    "subsection Time\n"
                                    "  set End time = 0.5\n"
                                    "  set Time step = " +
                                      number(dt) +
                                      "\n"
                                      "end\n"),
                             "damped_start");
    const Domain<2> domain(scene);
    FEMSolver<2>    solver(scene, domain, quiet());
    solver.set_initial_condition(
      [](const dealii::Point<2> &, unsigned int) { return 0.; },
      [](const dealii::Point<2> &x, unsigned int c) {
        return c == 0 ? std::cos(1.3 * x[0] + 0.2) * std::sin(x[1] + 0.5)
                      : std::sin(0.9 * x[0]) * std::cos(1.7 * x[1] - 0.4);
      });
    std::ostringstream log;
    solver.run(log);
    const auto &series = solver.receivers();
    EXPECT_NEAR(series.times().back(), 0.5, 1e-12);
    return series.displacement(0, series.n_times() - 1)[0];
  }
} // namespace

// The leapfrog start v^{-1/2} = v^0 - dt/2 M^-1 (F - K u^0 - C v^0) keeps
// the scheme second order in time when the initial velocity reaches the
// dashpots (without the C v^0 term the start is off by O(dt) there).
TEST(FEMAbsorbing, StartWithVelocityAtTheDashpotsIsSecondOrder)
{
  init_mpi();
  const double        reference = damped_box_end_displacement(0.5 / 800);
  std::vector<double> errors;
  for (const double dt : {0.5 / 25, 0.5 / 50, 0.5 / 100})
    errors.push_back(std::abs(damped_box_end_displacement(dt) - reference));
  std::cout << "FEM damped box, start with velocity: u_x(0.3, 0.7, 0.5) "
            << reference << ", errors at dt 0.02, 0.01, 0.005: " << errors[0]
            << ", " << errors[1] << ", " << errors[2] << "; orders "
            << std::log2(errors[0] / errors[1]) << ", "
            << std::log2(errors[1] / errors[2]) << "\n";
  EXPECT_GT(std::log2(errors[0] / errors[1]), 1.8);
  EXPECT_GT(std::log2(errors[1] / errors[2]), 1.8);
}

namespace
{
  // A smooth initial displacement of a free 2D box (no dashpots, no loads).
  double
  smooth_field(const dealii::Point<2> &x, const unsigned int c)
  {
    return c == 0 ? 0.01 * std::sin(2.1 * x[0] + 0.3) * std::cos(1.3 * x[1])
                  : 0.01 * std::cos(0.7 * x[0]) * std::sin(3.1 * x[1] + 1.);
  }

  // Pseudo-random nodal displacement: excites the highest modes.
  double
  rough_field(const dealii::Point<2> &x, const unsigned int c)
  {
    const double r = std::sin(91.7 * x[0] + 47.3 * x[1] + 13.1 * c) * 9871.3;
    return r - std::floor(r) - 0.5;
  }
} // namespace

// Undamped free box: kinetic + strain stays at its initial value.
TEST(FEMEnergy, FreeBoxIsBounded)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    box_2d(2, 1, 3, 0.25, "subsection Time\n set End time = 20\nend\n"),
    "free_box");
  const Domain<2> domain(scene);
  FEMSolver<2>    solver(scene, domain, quiet());
  solver.set_initial_condition(smooth_field, {});
  std::ostringstream log;
  solver.run(log);
  const auto &rows = solver.energies().rows();
  ASSERT_GT(rows.size(), 20u);
  // kinetic is the leap-frog 1/2 v^{n+1/2} M v^{n-1/2}: kinetic + strain is
  // then conserved exactly (to round-off) without damping and loads.
  const double e0 = rows.front().total();
  double       lo = e0, hi = e0, hi_first = 0, hi_second = 0, kinetic = 0;
  for (unsigned int i = 0; i < rows.size(); ++i)
    {
      const auto &row = rows[i];
      kinetic         = std::max(kinetic, row.kinetic / row.total());
      lo              = std::min(lo, row.total());
      hi              = std::max(hi, row.total());
      (2 * i < rows.size() ? hi_first : hi_second) =
        std::max(2 * i < rows.size() ? hi_first : hi_second, row.total());
      EXPECT_EQ(row.absorbed, 0.);
      EXPECT_EQ(row.load_work, 0.);
    }
  std::cout << "FEM free box Q3, " << solver.summary().n_steps
            << " steps at 0.9 of the bound: energy " << e0
            << ", relative range " << (hi - lo) / e0
            << ", max second half / max first half " << hi_second / hi_first
            << ", max kinetic / total " << kinetic << "\n";
  // Conservation alone holds for a state that never moves too: from rest
  // with strain only, the energy must pass into kinetic (equipartition
  // gives about 1/2 on average).
  EXPECT_GT(kinetic, 0.2);
  EXPECT_LT((hi - lo) / e0, 1e-10);
  EXPECT_LT(hi_second / hi_first, 1 + 1e-10);
}

// The time step bound from Lanczos is sharp: a rough start at 0.99 of it
// stays bounded, at 1.01 of it the run stops with an InstabilityError; a
// step above the bound needs Force time step.
TEST(FEMStability, BoundIsSharp)
{
  init_mpi();
  const auto make = [](const double dt, const bool force) {
    return read_scene_from_string(
      box_2d(1,
             1,
             2,
             0.125,
             "subsection Time\n set End time = " + number(400 * dt) +
               "\n set Time step = " + number(dt) +
               "\n set Force time step = " + (force ? "true" : "false") +
               "\nend\n"),
      "stability");
  };
  const Scene     probe = make(1e-4, false);
  const Domain<2> domain(probe);
  const double    bound =
    FEMSolver<2>(probe, domain, quiet()).summary().stability_bound;
  {
    const Scene  scene = make(0.99 * bound, false);
    FEMSolver<2> solver(scene, domain, quiet());
    solver.set_initial_condition(rough_field, {});
    std::ostringstream log;
    EXPECT_NO_THROW(solver.run(log));
    const auto &rows = solver.energies().rows();
    std::cout << "FEM stability: bound " << bound << "; at 0.99 bound "
              << "energy " << rows.front().total() << " -> "
              << rows.back().total() << "\n";
    // Just below the bound the leapfrog invariant is still conserved (as
    // in FEMEnergy.FreeBoxIsBounded), not merely bounded.
    double lo = rows.front().total(), hi = lo;
    for (const auto &row : rows)
      {
        lo = std::min(lo, row.total());
        hi = std::max(hi, row.total());
      }
    EXPECT_LT((hi - lo) / rows.front().total(), 1e-10);
  }
  {
    const Scene  scene = make(1.01 * bound, true);
    FEMSolver<2> solver(scene, domain, quiet());
    solver.set_initial_condition(rough_field, {});
    std::ostringstream log;
    try
      {
        solver.run(log);
        ADD_FAILURE() << "no InstabilityError at 1.01 times the bound";
      }
    catch (const InstabilityError &e)
      {
        std::cout << "  at 1.01 bound: " << e.what() << "\n";
        EXPECT_NE(std::string(e.what()).find("step"), std::string::npos);
      }
  }
  try
    {
      const Scene  scene = make(1.01 * bound, false);
      FEMSolver<2> solver(scene, domain, quiet());
      ADD_FAILURE() << "a step above the bound was accepted";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("Time step"), std::string::npos)
        << e.what();
      EXPECT_NE(std::string(e.what()).find("Force time step"),
                std::string::npos)
        << e.what();
    }
}

// K is linear in (lambda, mu) and M in rho: two materials with the same
// Poisson ratio give M^-1 K up to a factor, the same Lanczos sequence (the
// start vector depends on the mesh only) scaled, so the bound 2 /
// sqrt(lambda_max(M^-1 K)) scales exactly as sqrt(rho / (lambda + 2 mu))
// (measured to 2e-16).
TEST(FEMStability, BoundScalesWithTheWaveSpeed)
{
  init_mpi();
  // lambda / mu = 19 / 7 in both; expected ratio sqrt(2.3 / 3.3 * 6.6 / 1).
  const PlaneWaves a{1.9, 0.7, 2.3}, b{3.8, 1.4, 1.0};
  const double     expected =
    std::sqrt(a.rho / (a.lambda + 2 * a.mu) * (b.lambda + 2 * b.mu) / b.rho);
  for (const unsigned int p : {1u, 3u, 6u})
    {
      double bound[2];
      for (const unsigned int i : {0u, 1u})
        {
          const Scene scene = read_scene_from_string(
            box_2d(2, 1, p, 0.25, material(i == 0 ? a : b)),
            "bound_scaling");
          const Domain<2> domain(scene);
          bound[i] =
            FEMSolver<2>(scene, domain, quiet()).summary().stability_bound;
        }
      std::cout << "FEM stability bound Q" << p << ": " << bound[0] << " / "
                << bound[1] << " = " << bound[0] / bound[1] << ", expected "
                << expected << ", relative difference "
                << bound[0] / bound[1] / expected - 1 << "\n";
      EXPECT_NEAR(bound[0] / bound[1] / expected, 1., 1e-10) << "Q" << p;
    }
}

namespace
{
  // The largest difference of the receivers' velocity traces between a run
  // with the matrix-free and one with the assembled operator, and the
  // largest |v| of the first; @p start sets the initial state (or nothing).
  template <int dim>
  std::pair<double, double>
  operator_difference(const Scene                                 &scene,
                      const std::function<void(FEMSolver<dim> &)> &start)
  {
    init_mpi();
    const Domain<dim>   domain(scene);
    std::vector<double> traces[2];
    for (const auto kind :
         {FEMOperatorKind::matrix_free, FEMOperatorKind::assembled})
      {
        FEMSolver<dim> solver(scene, domain, quiet(kind));
        start(solver);
        std::ostringstream log;
        solver.run(log);
        auto &t = traces[kind == FEMOperatorKind::assembled];
        for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
          for (unsigned int c = 0; c < dim; ++c)
            for (const double x : solver.receivers().velocity_trace(r, c))
              t.push_back(x);
      }
    EXPECT_EQ(traces[0].size(), traces[1].size());
    double diff = 0, size = 0;
    for (unsigned int i = 0; i < std::min(traces[0].size(), traces[1].size());
         ++i)
      {
        diff = std::max(diff, std::fabs(traces[0][i] - traces[1][i]));
        size = std::max(size, std::fabs(traces[0][i]));
      }
    return {diff, size};
  }
} // namespace

// Both operators give the same run (to round-off), for Q2 and the highest
// degrees of the matrix-free kernels, Q5 and Q6.
TEST(FEMOperators, AssembledMatchesMatrixFree)
{
  for (const unsigned int p : {2u, 5u, 6u})
    {
      const auto [diff, size] = operator_difference<2>(
        read_scene_from_string(
          box_2d(2,
                 1,
                 p,
                 0.25,
                 "subsection Boundary conditions\n set Transmitting = 0, 2\n"
                 " set Fixed = 1\n set Fixed displacement = 0; 0\nend\n"
                 "subsection Receivers\n set Points = 0.3, 0.7; 2, 1\nend\n"
                 "subsection Time\n set End time = 2\nend\n"),
          "operators"),
        [](FEMSolver<2> &solver) {
          solver.set_initial_condition(smooth_field, {});
        });
      std::cout << "FEM operators, Q" << p
                << ": max |matrix-free - assembled| / max |v| = " << diff / size
                << " (max |v| " << size << ")\n";
      EXPECT_GT(size, 1e-3) << "Q" << p;
      EXPECT_LT(diff, 1e-10 * size) << "Q" << p;
    }
}

// The same in 3D with Q4, where the matrix-free operator runs on SIMD
// batches of cells (eight with AVX-512): 3 x 2 x 2 cells fill one batch and
// leave four lanes of the second empty, a loaded face and transmitting
// faces. Measured 6.8e-15.
TEST(FEMOperators, AssembledMatchesMatrixFreeSIMD3D)
{
  const auto [diff, size] = operator_difference<3>(
    read_scene_from_string(
      "set Dimension = 3\n"
      "set Methods = fem\n"
      "subsection Geometry\n set Lower corner = 0, 0, -1\n"
      " set Upper corner = 1.5, 1, 0\nend\n"
      "subsection FEM\n set Polynomial degree = 4\n set Cell size = 0.5\n"
      "end\n"
      "subsection Boundary conditions\n set Free = 5\n"
      " set Transmitting = 0, 1, 2, 3, 4\nend\n"
      "subsection Surface load\n set Boundary id = 5\n"
      " set Center = 0.75, 0.5, 0\n set Half width = 0.25\n"
      " set Time function = c6 bump\n set Pulse duration = 0.5\nend\n"
      "subsection Receivers\n set Points = 0.75, 0.5, 0; 1.4, 0.1, -0.6\n"
      "end\n"
      "subsection Time\n set End time = 1\nend\n",
      "operators_3d"),
    [](FEMSolver<3> &) {});
  std::cout
    << "FEM operators, 3D Q4: max |matrix-free - assembled| / max |v| = "
    << diff / size << "\n";
  EXPECT_GT(size, 1e-3);
  EXPECT_LT(diff, 1e-10 * size);
}

// The benchmark hook: apply_operator() leaves the run unchanged (bitwise),
// and operator_memory() of the assembled Q2 matrix on a 2D box holds its
// nonzeros: nodes couple iff they share a cell in x and in y, all 2 x 2
// components, so nnz = 4 c_x c_y with c = (m - 1)(2p + 1) + 2(p + 1) +
// m (p - 1)(p + 1) couplings per 1D node row; each costs a value (8 B) and
// an index (4 or 8 B).
TEST(FEMOperators, BenchmarkHook)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    box_2d(2, 1, 2, 0.25, "subsection Time\n set End time = 1\nend\n"),
    "hook");
  const Domain<2>     domain(scene);
  std::vector<double> energy[2];
  for (const bool apply : {false, true})
    {
      FEMSolver<2> solver(scene, domain, quiet(FEMOperatorKind::assembled));
      solver.set_initial_condition(smooth_field, {});
      if (apply)
        for (int i = 0; i < 3; ++i)
          solver.apply_operator();
      std::ostringstream log;
      solver.run(log);
      if (apply)
        solver.apply_operator();
      for (const auto &row : solver.energies().rows())
        energy[apply].push_back(row.kinetic + row.strain);
      if (apply)
        {
          const auto c = [](double m, double p) {
            return (m - 1) * (2 * p + 1) + 2 * (p + 1) + m * (p - 1) * (p + 1);
          };
          const double nnz = 4 * c(8, 2) * c(4, 2);
          const double mem = solver.operator_memory();
          std::cout << "FEM hook: assembled Q2 matrix " << mem << " B for "
                    << nnz << " nonzeros\n";
          EXPECT_GE(mem, 12 * nnz);
          EXPECT_LE(mem, 16 * nnz + 8 * solver.summary().n_dofs + 4096);
        }
    }
  ASSERT_FALSE(energy[0].empty());
  EXPECT_EQ(energy[0], energy[1]);
}

// The Lamb patch is integrated exactly even when the mesh does not follow
// its edges; a point force and the smooth time functions as well.
TEST(FEMLoads, PatchForceIsExact)
{
  init_mpi();
  // 3D: cells of 0.3, patch edges at +-0.5 cut cells.
  const Scene scene3 = read_scene_from_string(
    "set Methods = fem\n"
    "subsection Geometry\n set Lower corner = -1.05, -1.05, -0.6\n"
    " set Upper corner = 1.05, 1.05, 0\nend\n"
    "subsection FEM\n set Cell size = 0.3\nend\n"
    "subsection Surface load\n set Center = 0.1, 0, 0\n"
    " set Half width = 0.5\n set Amplitude = 2\nend\n"
    "subsection Receivers\n set Points =\nend\n",
    "patch3d");
  const Domain<3> domain3(scene3);
  const auto      f3 = FEMSolver<3>(scene3, domain3, quiet()).total_load(1.0);
  std::cout << "FEM patch load 3D (misaligned mesh): total force error "
            << std::fabs(f3[2] + 2.0) << "\n";
  EXPECT_NEAR(f3[2], -2.0, 1e-12);
  EXPECT_NEAR(f3[0], 0.0, 1e-14);
  EXPECT_NEAR(f3[1], 0.0, 1e-14);

  for (const std::string fn : {"triangle", "c6 bump", "ricker"})
    {
      const Scene scene = read_scene_from_string(
        box_2d(2,
               1,
               2,
               0.25,
               "subsection Surface load\n set Boundary id = 3\n"
               " set Center = 0.93, 1\n set Half width = 0.31\n"
               " set Time function = " +
                 fn + "\n set Pulse duration = 2\nend\n"),
        "patch2d");
      const Domain<2> domain(scene);
      const auto      f = FEMSolver<2>(scene, domain, quiet()).total_load(1.0);
      EXPECT_NEAR(f[1], -0.62, 1e-12) << fn; // f(T/2) = 1 for all three
      EXPECT_NEAR(f[0], 0.0, 1e-14) << fn;
    }

  const Scene point = read_scene_from_string(
    box_2d(2,
           1,
           3,
           0.25,
           "subsection Surface load\n set Boundary id = 3\n"
           " set Center = 0.77, 1\n set Half width = 0\n set Amplitude = 3\n"
           "end\n"),
    "point");
  const Domain<2> domain(point);
  const auto      fp = FEMSolver<2>(point, domain, quiet()).total_load(0.5);
  EXPECT_NEAR(fp[1], -1.5, 1e-12); // triangle: f(T/4) = 1/2
}

TEST(FEMInput, CellSizeMustDivideTheBox)
{
  init_mpi();
  const Scene scene =
    read_scene_from_string(box_2d(1, 1, 2, 0.3), "bad_cell_size");
  const Domain<2> domain(scene);
  try
    {
      FEMSolver<2> solver(scene, domain, quiet());
      ADD_FAILURE() << "no InputError";
    }
  catch (const InputError &e)
    {
      const std::string what = e.what();
      EXPECT_NE(what.find("Cell size"), std::string::npos) << what;
      EXPECT_NE(what.find("divide"), std::string::npos) << what;
    }
}

// A Gmsh mesh is refined until no edge is longer than Cell size.
TEST(FEMMesh, GmshMeshIsRefined)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    "set Methods = fem\n"
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
      std::string(ELASTOSPH_TEST_DATA) +
      "/small_box.msh\nend\n"
      "subsection FEM\n set Polynomial degree = 1\n set Cell size = 0.3\nend\n"
      "subsection Surface load\n set Boundary id = -1\nend\n"
      "subsection Receivers\n set Points =\nend\n",
    "gmsh");
  const Domain<3> domain(scene);
  FEMSolver<3>    solver(scene, domain, quiet());
  // Two unit cubes; edges 1 -> 0.5 -> 0.25 <= 0.3: two global
  // refinements, 2 x 8^2 cells.
  EXPECT_NEAR(solver.summary().cell_size, 0.25, 1e-9); // the file's digits
  EXPECT_EQ(solver.summary().n_cells, 128u);
}

namespace
{
  // The InputError's message that @p make throws; empty when none.
  std::string
  input_error(const std::function<void()> &make)
  {
    try
      {
        make();
      }
    catch (const InputError &e)
      {
        return e.what();
      }
    return "";
  }

  // 2D FEM scene on tests/data/l_shape.msh, the squares [0,1]^2, [1,2]x[0,1]
  // and [0,1]x[1,2] with ids 1 (y = 0), 2 (x = 2), 3 (the re-entrant faces
  // y = 1, x in [1, 2] and x = 1, y in [1, 2]), 4 (y = 2), 5 (x = 0); Q1 on
  // cells of 0.25, all free, no load; @p extra is appended.
  std::string
  l_shape(const std::string &extra)
  {
    return "set Dimension = 2\n"
           "set Methods = fem\n"
           "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
           std::string(ELASTOSPH_TEST_DATA) +
           "/l_shape.msh\nend\n"
           "subsection FEM\n set Polynomial degree = 1\n"
           " set Cell size = 0.25\nend\n"
           "subsection Boundary conditions\n set Free = 1, 2, 3, 4, 5\nend\n"
           "subsection Surface load\n set Boundary id = -1\nend\n"
           "subsection Receivers\n set Points =\nend\n"
           "subsection Time\n set End time = 0.5\nend\n"
           "subsection Output\n set Directory = " +
           temp_dir("l_shape") + "\nend\n" + extra;
  }
} // namespace

// A triangle mesh is refused by name (it used to pass --validate and then
// crash).
TEST(FEMMesh, SimplexMeshIsRefused)
{
  const Scene scene = read_scene_from_string(
    "set Dimension = 2\nset Methods = fem\n"
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
      std::string(ELASTOSPH_TEST_DATA) +
      "/triangles.msh\nend\n"
      "subsection Boundary conditions\n set Free = 1, 2, 3, 4\nend\n"
      "subsection Surface load\n set Boundary id = -1\nend\n"
      "subsection Receivers\n set Points =\nend\n",
    "triangles");
  const std::string what = input_error([&]() { const Domain<2> d(scene); });
  std::cout << "FEM triangle mesh: " << what << "\n";
  EXPECT_NE(what.find("entry 'Mesh file' in subsection 'Geometry'"),
            std::string::npos)
    << what;
  EXPECT_NE(what.find("triangles"), std::string::npos) << what;
  EXPECT_NE(what.find("recombine"), std::string::npos) << what;
}

// The refinement of a Gmsh mesh is predicted and refused before it is
// allocated: small_box.msh has 2 cells with edges of 1, Cell size 1e-3
// needs 10 levels, 2 x 8^10 = 2147483648 cells (> 2e7).
TEST(FEMMesh, RefinementIsCapped)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    "set Methods = fem\n"
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
      std::string(ELASTOSPH_TEST_DATA) +
      "/small_box.msh\nend\n"
      "subsection FEM\n set Polynomial degree = 1\n set Cell size = 1e-3\n"
      "end\n"
      "subsection Surface load\n set Boundary id = -1\nend\n"
      "subsection Receivers\n set Points =\nend\n",
    "gmsh_fine");
  const Domain<3>   domain(scene);
  const std::string what =
    input_error([&]() { FEMSolver<3> solver(scene, domain, quiet()); });
  std::cout << "FEM refinement cap: " << what << "\n";
  EXPECT_NE(what.find("entry 'Cell size' in subsection 'FEM'"),
            std::string::npos)
    << what;
  EXPECT_NE(what.find(" 10 global refinements"), std::string::npos) << what;
  EXPECT_NE(what.find(std::to_string(2UL << 30)), std::string::npos) << what;
}

// A receiver the scene check accepts (within 1e-9 of the domain diagonal
// of the boundary) is found, and reads the boundary point's values; one
// farther out is refused by name, not with an assertion.
TEST(FEMInput, ReceiverToleranceIsTheScenes)
{
  init_mpi();
  // Diagonal sqrt(5): the tolerance is 2.24e-9, 6.3 times the old one
  // (1e-9 of the cell diameter 0.354).
  const auto make = [](const std::string &points) {
    return read_scene_from_string(
      box_2d(2,
             1,
             2,
             0.25,
             "subsection Surface load\n set Boundary id = 3\n"
             " set Center = 1, 1\n set Half width = 0.25\nend\n"
             "subsection Time\n set End time = 1\nend\n"
             "subsection Receivers\n set Points = " +
               points + "\nend\n"),
      "receiver_tolerance");
  };
  const Scene        scene = make("1, 1; 1, 1.000000002");
  const Domain<2>    domain(scene);
  FEMSolver<2>       solver(scene, domain, quiet());
  std::ostringstream log;
  solver.run(log);
  const auto &rec  = solver.receivers();
  double      diff = 0, size = 0;
  for (unsigned int k = 0; k < rec.n_times(); ++k)
    for (unsigned int c = 0; c < 2; ++c)
      {
        diff = std::max(diff,
                        std::fabs(rec.displacement(1, k)[c] -
                                  rec.displacement(0, k)[c]));
        size = std::max(size, std::fabs(rec.displacement(0, k)[c]));
      }
  std::cout << "FEM receiver 2e-9 outside: max diff / max to the boundary "
               "point "
            << diff / size << " (max |u| " << size << ")\n";
  EXPECT_GT(size, 1e-3);
  EXPECT_LE(diff, 1e-12 * size);

  const Scene       far = make("1, 1; 1, 1.000001");
  const std::string what =
    input_error([&]() { FEMSolver<2> solver(far, domain, quiet()); });
  EXPECT_NE(what.find("entry 'Points' in subsection 'Receivers'"),
            std::string::npos)
    << what;
  EXPECT_NE(what.find("receiver 1 at (1, 1.000001)"), std::string::npos)
    << what;
}

// On a Gmsh mesh the FEM checks that the load meets the loaded id (the
// scene checks it for boxes only): a point force or patch off the id's
// faces is refused; one on it gives the exact total force.
TEST(FEMLoads, CenterMustBeOnTheLoadedFace)
{
  init_mpi();
  const auto make = [](const std::string &center, const double l) {
    return read_scene_from_string(
      l_shape("subsection Surface load\n set Boundary id = 4\n"
              " set Center = " +
              center + "\n set Half width = " + number(l) + "\nend\n"),
      "l_load");
  };
  const Scene     probe = make("0.5, 2", 0);
  const Domain<2> domain(probe);
  for (const double l : {0., 0.2})
    {
      const Scene       off = make("0.5, 1", l);
      const std::string what =
        input_error([&]() { FEMSolver<2> solver(off, domain, quiet()); });
      std::cout << "FEM load off the face (Half width " << l << "): " << what
                << "\n";
      EXPECT_NE(what.find("entry 'Center' in subsection 'Surface load'"),
                std::string::npos)
        << what;
      EXPECT_NE(what.find("Boundary id 4"), std::string::npos) << what;
    }
  // On the face y = 2: the triangle pulse (Pulse duration 2) peaks at 1.
  for (const double l : {0., 0.25})
    {
      const Scene scene = make("0.5, 2", l);
      const auto  f     = FEMSolver<2>(scene, domain, quiet()).total_load(1.0);
      EXPECT_NEAR(f[1], l > 0 ? -2 * l : -1., 1e-12) << l;
      EXPECT_NEAR(f[0], 0., 1e-14) << l;
    }
}

// A Fixed displacement without a value before t = 0 (sqrt(t)) starts with
// the one-sided u^{-1} = 2 g(0) - g(dt) (it used to give NaN and an
// 'unstable' run); a non-finite one is named.
TEST(FEMFixed, DisplacementNeedsNoNegativeTime)
{
  init_mpi();
  const auto make = [](const std::string &g) {
    return read_scene_from_string(
      box_2d(2,
             1,
             1,
             0.25,
             "subsection Boundary conditions\n set Fixed = 0\n"
             " set Fixed displacement = " +
               g +
               "; 0\nend\n"
               "subsection Receivers\n set Points = 0, 0.5; 1, 0.5\n"
               " set Interval = 0.1\nend\n"
               "subsection Time\n set End time = 0.5\nend\n"),
      "fixed_sqrt");
  };
  const Scene     scene = make("0.01*sqrt(t)");
  const Domain<2> domain(scene);
  {
    FEMSolver<2>       solver(scene, domain, quiet());
    std::ostringstream log;
    EXPECT_NO_THROW(solver.run(log));
    const auto &rec   = solver.receivers();
    double      worst = 0, inside = 0;
    for (unsigned int k = 0; k < rec.n_times(); ++k)
      {
        const double t = rec.times()[k];
        worst =
          std::max(worst,
                   std::fabs(rec.displacement(0, k)[0] - 0.01 * std::sqrt(t)));
        inside = std::max(inside, std::fabs(rec.displacement(1, k)[0]));
        EXPECT_TRUE(std::isfinite(rec.velocity(1, k)[0])) << k;
      }
    std::cout << "FEM Fixed 0.01 sqrt(t): max |u_x - g| on the face " << worst
              << ", max |u_x| at (1, 0.5) " << inside << "\n";
    EXPECT_LE(worst, 1e-15);
    EXPECT_GT(inside, 1e-4);
  }
  // Not finite at t = 0 (set-up), and only from t = 0.15 to 0.35 (run).
  for (const std::string g : {"1/t", "sqrt(abs(t-0.25)-0.1)"})
    {
      const std::string what = input_error([&]() {
        const Scene        bad = make(g);
        FEMSolver<2>       solver(bad, domain, quiet());
        std::ostringstream log;
        solver.run(log);
      });
      std::cout << "FEM Fixed " << g << ": " << what << "\n";
      EXPECT_NE(what.find("entry 'Fixed displacement' in subsection 'Boundary "
                          "conditions'"),
                std::string::npos)
        << what;
      EXPECT_NE(what.find("not finite at "), std::string::npos) << what;
      EXPECT_NE(what.find("t = 0"), std::string::npos) << what;
    }
}

// A pulse shorter than the step: the automatic step is capped at a
// quarter of it (before, 3 steps of 0.033 missed a pulse of 0.02 and the
// run was all zeros); a given longer step is refused unless forced.
TEST(FEMInput, ShortPulseLimitsTheStep)
{
  init_mpi();
  const auto make = [](const std::string &time) {
    return read_scene_from_string(
      box_2d(2,
             1,
             2,
             0.25,
             "subsection Surface load\n set Boundary id = 3\n"
             " set Center = 1, 1\n set Half width = 0.25\n"
             " set Pulse duration = 0.02\nend\n"
             "subsection Receivers\n set Points = 1, 1\nend\n"
             "subsection Time\n set End time = 0.1\n" +
               time + "end\n"),
      "short_pulse");
  };
  const Scene     scene = make("");
  const Domain<2> domain(scene);
  {
    FEMSolver<2>       solver(scene, domain, quiet());
    std::ostringstream log;
    solver.run(log);
    double peak = 0;
    for (const double u : solver.receivers().displacement_trace(0, 1))
      peak = std::max(peak, std::fabs(u));
    std::cout << "FEM pulse 0.02: dt " << solver.time_step() << " (bound "
              << solver.summary().stability_bound << "), max |u_y| " << peak
              << "\n";
    EXPECT_LE(solver.time_step(), 0.005 * (1 + 1e-12));
    EXPECT_LT(solver.time_step(), 0.5 * solver.summary().stability_bound);
    EXPECT_GT(peak, 1e-4);
  }
  const Scene       given = make(" set Time step = 0.031\n");
  const std::string what =
    input_error([&]() { FEMSolver<2> solver(given, domain, quiet()); });
  std::cout << "FEM Time step 0.031, pulse 0.02: " << what << "\n";
  EXPECT_NE(what.find("entry 'Time step' in subsection 'Time'"),
            std::string::npos)
    << what;
  EXPECT_NE(what.find("Pulse duration"), std::string::npos) << what;
  const Scene forced =
    make(" set Time step = 0.031\n set Force time step = true\n");
  EXPECT_NEAR(FEMSolver<2>(forced, domain, quiet()).time_step(),
              0.1 / 4,
              1e-15);
}

// receivers.csv / .h5, energy.csv and the .pvd series are written and the
// CSV reads back bit for bit.
TEST(FEMOutput, FilesAreWritten)
{
  init_mpi();
  const std::string dir = temp_dir("files");
  std::filesystem::remove_all(dir);
  const Scene scene = read_scene_from_string(
    box_2d(2,
           1,
           2,
           0.25,
           "subsection Surface load\n set Boundary id = 3\n"
           " set Center = 1, 1\nend\n"
           "subsection Boundary conditions\n set Transmitting = 0, 1, 2\n"
           "end\n"
           "subsection Receivers\n set Points = 1, 1; 1.5, 1\n"
           " set Interval = 0.05\nend\n"
           "subsection Time\n set End time = 1\nend\n"
           "subsection Output\n set Directory = " +
             dir + "\n set Snapshot interval = 0.5\nend\n"),
    "files");
  const Domain<2> domain(scene);
  FEMOptions      options;
  options.write_output = true;
  FEMSolver<2>       solver(scene, domain, options);
  std::ostringstream log;
  solver.run(log);
  for (const std::string f : {"receivers.csv",
                              "receivers.h5",
                              "energy.csv",
                              "solution.pvd",
                              "solution_0000.pvtu",
                              "solution_0002.pvtu"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/fem/" + f)) << f;
  std::ifstream csv(dir + "/fem/receivers.csv");
  std::string   header;
  std::getline(csv, header);
  EXPECT_EQ(header, "receiver,x,y,t,ux,uy,vx,vy");
  std::ifstream energy(dir + "/fem/energy.csv");
  std::getline(energy, header);
  EXPECT_EQ(header, "step,t,kinetic,strain,load_work,absorbed,total");

  const auto &rec  = solver.receivers();
  const auto  back = ReceiverSeries<2>::read_csv(dir + "/fem/receivers.csv");
  ASSERT_EQ(back.n_receivers(), 2u);
  ASSERT_EQ(back.n_times(), 21u); // t = 0, 0.05, ..., 1
  for (unsigned int r = 0; r < 2; ++r)
    for (unsigned int k = 0; k < rec.n_times(); ++k)
      {
        EXPECT_EQ(back.times()[k], rec.times()[k]);
        EXPECT_EQ(back.velocity(r, k), rec.velocity(r, k));
        EXPECT_EQ(back.displacement(r, k), rec.displacement(r, k));
      }
  EXPECT_NEAR(rec.times()[20], 1.0, 1e-12);
  // Each sample is the first step at or after k x 0.05, at that step's own
  // time (no interpolation between steps: the error measures resample).
  const double dt = solver.time_step();
  ASSERT_LT(dt, 0.05);
  for (unsigned int k = 0; k < rec.n_times(); ++k)
    {
      const double t = rec.times()[k];
      EXPECT_NEAR(t / dt, std::round(t / dt), 1e-9) << k;
      EXPECT_GE(t, 0.05 * k - 1e-9 * dt) << k;
      EXPECT_LT(t, 0.05 * k + dt - 1e-9 * dt) << k;
    }

  // HDF5: the datasets, and the optional "raw" group.
  rec.write_hdf5(dir + "/raw.h5", &rec);
  for (const std::string f : {"/fem/receivers.h5", "/raw.h5"})
    {
      dealii::HDF5::File h5(dir + f, dealii::HDF5::File::FileAccessMode::open);
      auto               v = h5.open_dataset("velocity");
      EXPECT_EQ(v.get_dimensions(), (std::vector<hsize_t>{2, 21, 2}));
      const auto data = v.read<std::vector<double>>();
      EXPECT_EQ(data[(1 * 21 + 7) * 2 + 1], rec.velocity(1, 7)[1]);
      EXPECT_EQ(h5.open_dataset("time").read<std::vector<double>>(),
                rec.times());
      EXPECT_EQ(h5.open_dataset("positions").get_dimensions(),
                (std::vector<hsize_t>{2, 2}));
      if (f == "/raw.h5")
        {
          auto raw = h5.open_group("raw").open_dataset("displacement");
          EXPECT_EQ(raw.read<std::vector<double>>()[5],
                    rec.displacement(0, 2)[1]);
        }
    }
  // The load pushes the surface down.
  EXPECT_LT(rec.displacement(0, 20)[1], 0.);
  // Energy balance: total - load_work + absorbed stays 0 from rest.
  double worst = 0, scale = 0;
  for (const auto &row : solver.energies().rows())
    {
      worst = std::max(worst, std::fabs(row.balance()));
      scale = std::max(scale, row.load_work);
    }
  std::cout << "FEM energy balance (dashpots and load): max |total - work + "
               "absorbed| / max work = "
            << worst / scale << "\n";
  EXPECT_LT(worst, 1e-10 * scale);
  std::filesystem::remove_all(dir);
}

// Run by ctest (tests/regression) as `mpirun -np 1` and then `-np 2` with
// ELASTOSPH_FEM_MPI_DIR set: each run writes its traces, the 2-rank run
// compares with the 1-rank one. Skipped in the plain unit-test run.
TEST(FEMParallel, RankInvariance)
{
  init_mpi();
  const char *env = std::getenv("ELASTOSPH_FEM_MPI_DIR");
  if (!env)
    GTEST_SKIP() << "run by the ctest cases fem_mpi_np1 / fem_mpi_np2";
  const std::string  dir = env;
  const unsigned int n_ranks =
    dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
  const Scene scene = read_scene_from_string(
    box_2d(3,
           1.5,
           2,
           0.125,
           "subsection Surface load\n set Boundary id = 3\n"
           " set Center = 1.5, 1.5\n set Half width = 0.25\nend\n"
           "subsection Boundary conditions\n set Transmitting = 0, 1, 2\n"
           "end\n"
           "subsection Receivers\n set Points = 1.5, 1.5; 2.5, 1.5; 0.2, 0.3\n"
           "end\n"
           "subsection Time\n set End time = 3\nend\n"
           "subsection Output\n set Directory = " +
             dir + "/np" + std::to_string(n_ranks) + "\nend\n"),
    "rank_invariance");
  const Domain<2>    domain(scene);
  FEMOptions         options;
  FEMSolver<2>       solver(scene, domain, options);
  std::ostringstream log;
  solver.run(log);
  if (n_ranks == 1)
    return;
  const auto reference =
    ReceiverSeries<2>::read_csv(dir + "/np1/fem/receivers.csv");
  const auto &rec = solver.receivers();
  ASSERT_EQ(reference.n_times(), rec.n_times());
  ASSERT_EQ(reference.n_receivers(), rec.n_receivers());
  // Relative to the largest value of the receiver's displacement and
  // velocity (a component that is zero by symmetry has only round-off).
  for (unsigned int r = 0; r < rec.n_receivers(); ++r)
    for (const bool velocity : {false, true})
      {
        double diff = 0, size = 0;
        for (unsigned int k = 0; k < rec.n_times(); ++k)
          {
            const auto a =
              velocity ? rec.velocity(r, k) : rec.displacement(r, k);
            const auto b = velocity ? reference.velocity(r, k)
                                    : reference.displacement(r, k);
            for (unsigned int c = 0; c < 2; ++c)
              {
                diff = std::max(diff, std::fabs(a[c] - b[c]));
                size = std::max(size, std::fabs(b[c]));
              }
          }
        if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
          std::cout << "FEM " << n_ranks << " vs 1 rank, receiver " << r
                    << (velocity ? " velocity" : " displacement")
                    << ": max diff / max " << diff / size << "\n";
        EXPECT_LE(diff, 1e-10 * size);
      }
}

// Run by ctest (fem_mpi_stdin, tests/regression) with
// ELASTOSPH_FEM_STDIN_DIR set, after the program ran prm/lamb_3d_fem.prm
// (coarsened) on 2 ranks once from a file (file/) and once from standard
// input (stdin/): the traces must agree, so every rank ran the scene that
// rank 0 read. Skipped in the plain unit-test run.
TEST(FEMParallel, StdinMatchesFile)
{
  const char *env = std::getenv("ELASTOSPH_FEM_STDIN_DIR");
  if (!env)
    GTEST_SKIP() << "run by the ctest case fem_mpi_stdin";
  const std::string dir = env;
  const auto        file =
    ReceiverSeries<3>::read_csv(dir + "/file/fem/receivers.csv");
  const auto stdin_run =
    ReceiverSeries<3>::read_csv(dir + "/stdin/fem/receivers.csv");
  // The scene's two receivers, sampled from t = 0 to the end time 1.
  ASSERT_EQ(file.n_receivers(), 2u);
  ASSERT_EQ(stdin_run.n_receivers(), 2u);
  ASSERT_EQ(stdin_run.n_times(), file.n_times());
  ASSERT_GE(file.n_times(), 3u);
  EXPECT_NEAR(file.times().back(), 1., 1e-12);
  double diff = 0, size = 0;
  for (unsigned int r = 0; r < 2; ++r)
    {
      EXPECT_EQ(stdin_run.positions()[r], file.positions()[r]) << r;
      for (unsigned int k = 0; k < file.n_times(); ++k)
        {
          EXPECT_EQ(stdin_run.times()[k], file.times()[k]) << k;
          for (const bool velocity : {false, true})
            {
              const auto a = velocity ? stdin_run.velocity(r, k)
                                      : stdin_run.displacement(r, k);
              const auto b =
                velocity ? file.velocity(r, k) : file.displacement(r, k);
              for (unsigned int c = 0; c < 3; ++c)
                {
                  diff = std::max(diff, std::fabs(a[c] - b[c]));
                  size = std::max(size, std::fabs(b[c]));
                }
            }
        }
    }
  std::cout << "FEM scene from stdin vs file, 2 ranks: max |diff| " << diff
            << ", max |value| " << size << "\n";
  // Nonzero traces: two runs that stayed at rest cannot agree trivially.
  EXPECT_GT(size, 1e-3);
  EXPECT_LE(diff, 1e-10 * size);
}

// Dirichlet DoFs and free-surface points found on every rank count (run
// by ctest on 2 and 3 ranks too, fem_mpi_fixed_np*): an owned DoF at the
// L's re-entrant corner touches a Fixed face only through a cell another
// rank may own (2 ranks used to give u_x = 0.00986 at (1, 1) instead of
// the prescribed 0.01, and 48 surface points instead of 49).
TEST(FEMParallel, FixedFacesOnEveryRank)
{
  init_mpi();
  const unsigned int rank =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  const std::string q2 = "subsection FEM\n set Polynomial degree = 2\nend\n"
                         "subsection Time\n set End time = 0.5\nend\n";
  {
    const Scene scene = read_scene_from_string(
      l_shape(q2 + "subsection Boundary conditions\n set Fixed = 3\n"
                   " set Fixed displacement = 0.01; 0\n set Free = 1, 2, 4, 5\n"
                   "end\n"
                   "subsection Receivers\n set Points = 1, 1; 1.5, 1; 1, 1.5\n"
                   " set Interval = 0.1\nend\n"),
      "l_fixed_corner");
    const Domain<2>    domain(scene);
    FEMSolver<2>       solver(scene, domain, quiet());
    std::ostringstream log;
    solver.run(log);
    const auto &rec   = solver.receivers();
    double      worst = 0;
    for (unsigned int r = 0; r < 3; ++r)
      for (unsigned int k = 0; k < rec.n_times(); ++k)
        worst = std::max({worst,
                          std::fabs(rec.displacement(r, k)[0] - 0.01),
                          std::fabs(rec.displacement(r, k)[1]),
                          std::fabs(rec.velocity(r, k)[0]),
                          std::fabs(rec.velocity(r, k)[1])});
    if (rank == 0)
      std::cout << "FEM L-shape, "
                << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)
                << " ranks: max |u - (0.01, 0)|, |v| on the Fixed faces "
                << worst << " (" << rec.n_times() << " samples)\n";
    EXPECT_LE(worst, 1e-15);
  }
  {
    // Free faces of length 6 with Q2 on cells of 0.25: nodes 0.125 apart
    // along an open path, 6 / 0.125 + 1 = 49.
    const Scene scene = read_scene_from_string(
      l_shape(q2 + "subsection Boundary conditions\n set Fixed = 1\n"
                   " set Fixed displacement = 0.01; 0\n set Free = 2, 3, 4, 5\n"
                   "end\n"
                   "subsection Receivers\n set Surface times = 0.5\nend\n"),
      "l_surface");
    const Domain<2>    domain(scene);
    FEMSolver<2>       solver(scene, domain, quiet());
    std::ostringstream log;
    solver.run(log);
    if (rank == 0)
      {
        const auto &points = solver.surface_samples().points;
        std::set<std::pair<double, double>> distinct;
        for (const auto &p : points)
          distinct.emplace(p[0], p[1]);
        std::cout << "FEM L-shape surface points: " << points.size() << " ("
                  << distinct.size() << " distinct)\n";
        EXPECT_EQ(points.size(), 49u);
        EXPECT_EQ(distinct.size(), 49u);
      }
  }
}

// A failure on one rank stops all of them (ctest fem_mpi_fixed_np*; it used
// to leave the others waiting in MPI_Barrier): here rank 0 cannot create
// the output folder.
TEST(FEMParallel, FailureStopsEveryRank)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    box_2d(1,
           1,
           1,
           0.25,
           "subsection Output\n set Directory = /dev/null/elastosph\nend\n"),
    "no_output");
  const Domain<2> domain(scene);
  FEMOptions      options;
  options.write_output = true;
  FEMSolver<2>       solver(scene, domain, options);
  std::ostringstream log;
  EXPECT_THROW(solver.run(log), std::exception);
}

namespace
{
  struct LambErrors
  {
    double        centre = 0, outside = 0, seconds = 0;
    unsigned long dofs = 0;
  };

  // The paper's scene with FEM at degree @p p and cell size @p h, up to
  // t = 5 (before reflections from the side faces reach the receivers):
  // max |v_z - v_z,exact| / max |v_z,exact| at the load centre and at
  // (2, 0, 0).
  // With @p smooth the c6 bump pulse (T = 2), whose exact solution has no
  // kinks, instead of the triangle.
  LambErrors
  lamb_errors(const unsigned int p, const double h, const bool smooth = false)
  {
    std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
    std::ostringstream text;
    text << in.rdbuf() << "\nset Methods = fem\n"
         << (smooth ? "subsection Surface load\n set Time function = c6 "
                      "bump\nend\n"
                    : "")
         << "subsection FEM\n set Polynomial degree = " << p
         << "\n set Cell size = " << h << "\nend\n"
         << "subsection Time\n set End time = 5\nend\n"
         << "subsection Receivers\n set Interval = 0.05\nend\n";
    const Scene     scene = read_scene_from_string(text.str(), "lamb_3d.prm");
    const Domain<3> domain(scene);
    FEMSolver<3>    solver(scene, domain, quiet());
    std::ostringstream log;
    solver.run(log);
    const auto &rec = solver.receivers();

    analytic::SurfaceLoad load;
    if (smooth)
      load.time_function = analytic::TimeFunction::c6_bump;
    const analytic::Lamb3D lamb(analytic::Material{}, load);
    LambErrors             e;
    for (unsigned int r = 0; r < 2; ++r)
      {
        const auto x     = rec.positions()[r];
        const auto exact = lamb.trace(x[0], x[1], rec.times()).velocity_z;
        const auto v     = rec.velocity_trace(r, 2);
        double     diff = 0, size = 0;
        for (unsigned int k = 0; k < v.size(); ++k)
          {
            diff = std::max(diff, std::fabs(v[k] - exact[k]));
            size = std::max(size, std::fabs(exact[k]));
          }
        (r == 0 ? e.centre : e.outside) = diff / size;
      }
    e.seconds = solver.summary().stepping_seconds;
    e.dofs    = solver.summary().n_dofs;
    return e;
  }
} // namespace

// FEM on Lamb's problem against the analytic solution: the relative max
// error of v_z at the load centre and at (2, 0, 0), and its decrease from
// cell size 0.5 to 0.25 (Q1, to keep the test fast; Q2 in doc/fem.md).
TEST(FEMLamb, AgainstAnalytic)
{
  init_mpi();
  const LambErrors coarse = lamb_errors(1, 0.5);
  const LambErrors fine   = lamb_errors(1, 0.25);
  std::cout << "FEM Lamb 3D, Q1, relative max error of v_z up to t = 5:\n"
            << "  h = 0.5:  centre " << coarse.centre << ", (2,0,0) "
            << coarse.outside << " (" << coarse.dofs << " DoFs, "
            << coarse.seconds << " s)\n"
            << "  h = 0.25: centre " << fine.centre << ", (2,0,0) "
            << fine.outside << " (" << fine.dofs << " DoFs, " << fine.seconds
            << " s)\n";
  // Measured (doc/fem.md): 0.396, 0.564 at h = 0.5; 0.186, 0.323 at 0.25.
  EXPECT_LT(coarse.centre, 0.45);
  EXPECT_LT(coarse.outside, 0.65);
  EXPECT_LT(fine.centre, 0.22);
  EXPECT_LT(fine.outside, 0.37);
  EXPECT_LT(fine.centre, 0.6 * coarse.centre);
  EXPECT_LT(fine.outside, 0.7 * coarse.outside);
}

// Higher degrees with a smooth pulse (c6 bump): Q2 from cell size 1 to 0.5
// converges at an order above 1.5, and Q4 on cells of 1, with the same
// DoFs as Q2 on cells of 0.5 (186591), is more accurate than it.
TEST(FEMLamb, HigherDegreesWithASmoothPulse)
{
  init_mpi();
  const LambErrors q2_coarse = lamb_errors(2, 1.0, true);
  const LambErrors q2_fine   = lamb_errors(2, 0.5, true);
  const LambErrors q4        = lamb_errors(4, 1.0, true);
  std::cout << "FEM Lamb 3D, c6 bump, relative max error of v_z up to t = 5 "
               "(centre, (2,0,0)):\n"
            << "  Q2 h = 1:   " << q2_coarse.centre << ", " << q2_coarse.outside
            << "\n  Q2 h = 0.5: " << q2_fine.centre << ", " << q2_fine.outside
            << "\n  Q4 h = 1:   " << q4.centre << ", " << q4.outside << "\n";
  EXPECT_EQ(q4.dofs, q2_fine.dofs);
  for (const auto &[coarse, fine] :
       {std::pair{q2_coarse.centre, q2_fine.centre},
        std::pair{q2_coarse.outside, q2_fine.outside}})
    EXPECT_GT(std::log2(coarse / fine), 1.5) << coarse << " -> " << fine;
  // Measured: Q2 0.675, 0.690 -> 0.110, 0.208 (orders 2.6, 1.7); Q4 0.057,
  // 0.103 (about half of Q2's at the same DoFs).
  EXPECT_LT(q4.centre, 0.7 * q2_fine.centre);
  EXPECT_LT(q4.outside, 0.7 * q2_fine.outside);
  EXPECT_LT(q4.outside, 0.13);
}

// For doc/fem.md (slow, run by hand with --gtest_also_run_disabled_tests):
// the Lamb errors for Q1-Q3 on two cell sizes.
TEST(FEMLamb, DISABLED_Table)
{
  init_mpi();
  for (const unsigned int p : {1u, 2u, 3u})
    for (const double h : {0.5, 0.25})
      {
        const LambErrors e = lamb_errors(p, h);
        std::cout << "Q" << p << " h " << h << ": centre " << e.centre
                  << ", (2,0,0) " << e.outside << ", " << e.dofs
                  << " DoFs, stepping " << e.seconds << " s\n";
      }
}

// For doc/fem.md: matrix-free against assembled on the paper's scene (Q2,
// cell size 0.5, t = 8) and the stepping throughput of each.
TEST(FEMThroughput, DISABLED_PaperScene)
{
  init_mpi();
  std::ifstream      in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
  std::ostringstream text;
  text << in.rdbuf() << "\nset Methods = fem\n";
  const Scene     scene = read_scene_from_string(text.str(), "lamb_3d.prm");
  const Domain<3> domain(scene);
  for (const unsigned int p : {1u, 2u, 3u})
    for (const auto kind :
         {FEMOperatorKind::matrix_free, FEMOperatorKind::assembled})
      {
        Scene s                 = scene;
        s.fem.polynomial_degree = p;
        FEMSolver<3> solver(s, domain, quiet(kind));
        solver.run(std::cout);
        const auto &sum = solver.summary();
        std::cout << "Q" << p << " " << sum.operator_name << ": setup "
                  << sum.setup_seconds << " s, stepping "
                  << sum.stepping_seconds << " s, operator "
                  << sum.operator_seconds << " s for " << sum.n_steps
                  << " steps of " << sum.n_dofs << " DoFs: "
                  << sum.n_dofs * double(sum.n_steps) / sum.operator_seconds /
                       1e6
                  << " MDoF/s in K u, " << sum.dof_steps_per_second / 1e6
                  << " MDoF steps/s overall\n";
      }
}

// A traction that is finite at t = 0 but not from t = 0.03 to 0.07 stops
// the run naming the entry and the time, on every rank (the check is
// collective), not as an energy blow-up of unknown cause.
TEST(FEMInput, TractionThatTurnsNonFinite)
{
  init_mpi();
  const Scene scene = read_scene_from_string(
    box_2d(1,
           1,
           1,
           0.25,
           "subsection Traction\n set Boundary ids = 3\n"
           " set Expression = 0; sqrt(abs(t-0.05)-0.02)\nend\n"
           "subsection Time\n set End time = 0.2\n set Time step = 0.01\n"
           "end\n"),
    "traction_nan");
  const Domain<2>   domain(scene);
  const std::string what = input_error([&]() {
    FEMSolver<2>       solver(scene, domain, quiet());
    std::ostringstream log;
    solver.run(log);
  });
  std::cout << "FEM traction sqrt(|t - 0.05| - 0.02): " << what << "\n";
  EXPECT_NE(what.find("entry 'Expression' in subsection 'Traction'"),
            std::string::npos)
    << what;
  EXPECT_NE(what.find("not finite"), std::string::npos) << what;
  const auto   at = what.find(" at t = ");
  const double t  = std::stod(what.substr(at + 8));
  EXPECT_GT(t, 0.03);
  EXPECT_LT(t, 0.07);
}
