// Dirichlet particles follow g(x, t) exactly; snapshots are written as a
// .pvd series of VTU files with every particle and field; a run that blows
// up stops with a message naming step, time and particle.
#include <elastosph/base/exceptions.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_solver.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

using namespace elastosph;

namespace
{
  std::string
  box_2d(const std::string &extra, const std::string &dir)
  {
    return "set Dimension = 2\n"
           "subsection Geometry\n set Lower corner = 0, 0\n"
           " set Upper corner = 2, 1\nend\n"
           "subsection SPH\n set Particle spacing = 0.125\n"
           " set Smoothing length = 0.125\n"
           " set Summation by parts order = 4\nend\n"
           "subsection Surface load\n set Boundary id = -1\n"
           " set Center = 0, 0\nend\n"
           "subsection Receivers\n set Points = 1, 1\nend\n"
           "subsection Output\n set Directory = " +
           dir + "\n set Plot = false\nend\n" + extra;
  }
  // A per-process directory under the system's temporary one, emptied.
  std::string
  fresh_directory(const std::string &prefix)
  {
    const auto dir = (std::filesystem::temp_directory_path() /
                      (prefix + std::to_string(::getpid())))
                       .string();
    std::filesystem::remove_all(dir);
    return dir;
  }
} // namespace

TEST(SPHOutputs, DirichletAndSnapshots)
{
  const auto  dir   = fresh_directory("elastosph_out_");
  const Scene scene = read_scene_from_string(
    box_2d("subsection Boundary conditions\n set Fixed = 2\n"
           " set Fixed displacement = 0; 0.01*t*x\n"
           " set Transmitting = 0, 1, 3\nend\n"
           "subsection Time\n set End time = 1\nend\n"
           "subsection Output\n set Snapshot interval = 0.5\nend\n",
           dir),
    "dirichlet.prm");
  const Domain<2>    domain(scene);
  SPHSolver<2>       solver(scene, domain);
  std::ostringstream log;
  solver.run(log);
  // The bottom particles (id 2, y = 0) hold u = (0, 0.01 t x) at the end
  // (the run ends one step past End time, see SPHSolver::run)
  const auto  &x       = solver.discretization().particles().position;
  const double t       = solver.current_time();
  unsigned int n_fixed = 0;
  for (unsigned int a = 0; a < solver.discretization().n_particles(); ++a)
    if (std::abs(x[a][1]) < 1e-12)
      {
        ++n_fixed;
        EXPECT_NEAR(solver.displacement()[2 * a], 0.0, 1e-15);
        EXPECT_NEAR(solver.displacement()[2 * a + 1],
                    0.01 * t * x[a][0],
                    1e-12);
        // and report v = g_t = (0, 0.01 x) (until session 13 their v^n came
        // from the row's elastic force: off by up to 0.07, 3x the value).
        EXPECT_NEAR(solver.velocity()[2 * a], 0.0, 1e-12);
        EXPECT_NEAR(solver.velocity()[2 * a + 1], 0.01 * x[a][0], 1e-12);
      }
  EXPECT_EQ(n_fixed, 17u);
  // Snapshots at t = 0, 0.5, 1: three VTU files listed in the .pvd, each
  // with all 153 particles.
  std::ifstream pvd(dir + "/sph/particles.pvd");
  ASSERT_TRUE(pvd.good());
  std::stringstream text;
  text << pvd.rdbuf();
  unsigned int n_files = 0;
  for (std::size_t pos = 0;
       (pos = text.str().find("particles_", pos)) != std::string::npos;
       ++pos)
    ++n_files;
  EXPECT_EQ(n_files, 3u);
  std::ifstream     vtu(dir + "/sph/particles_1.vtu");
  std::stringstream v;
  v << vtu.rdbuf();
  EXPECT_NE(v.str().find("NumberOfPoints=\"153\""), std::string::npos);
  EXPECT_NE(v.str().find("displacement"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sph/receivers.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sph/energy.csv"));
  std::filesystem::remove_all(dir);
}

TEST(SPHOutputs, EnergyBalanceWithAMovingDirichletFace)
{
  // The bottom face shaken by g = (0, 0.01 sin(3t) x), the other faces
  // transmitting, leapfrog: kinetic + strain - work + absorbed stays within
  // 8 % of the largest energy over t in [0, 4] (measured 5.5 %; the
  // remainder falls with the spacing: 2.5 % at half of it, order 6).
  // Before session 13 the corner particles, Dirichlet and on a
  // transmitting face, counted a dashpot dissipation that does not act and
  // the fixed particles reported v^n from their elastic force: 16.6 %.
  const auto  dir   = fresh_directory("elastosph_balance_");
  const Scene scene = read_scene_from_string(
    box_2d("subsection Boundary conditions\n set Fixed = 2\n"
           " set Fixed displacement = 0; 0.01*sin(3*t)*x\n"
           " set Transmitting = 0, 1, 3\nend\n"
           "subsection Time\n set End time = 4\n"
           " set Integrator = leapfrog\nend\n"
           "subsection Output\n set Energy interval = 5\nend\n",
           dir),
    "balance.prm");
  const Domain<2>    domain(scene);
  SPHSolver<2>       solver(scene, domain);
  std::ostringstream log;
  solver.run(log);
  const auto rows = EnergySeries::read_csv(dir + "/sph/energy.csv").rows();
  ASSERT_GT(rows.size(), 10u);
  double e_max = 0, drift = 0;
  for (const auto &row : rows)
    {
      e_max = std::max(e_max, row.total());
      drift = std::max(drift, std::abs(row.balance() - rows[0].balance()));
    }
  EXPECT_GT(e_max, 1e-4);
  std::cout << "[measured] energy balance drift " << drift / e_max
            << " of the largest energy " << e_max << "\n";
  EXPECT_LT(drift, 0.08 * e_max);
  std::filesystem::remove_all(dir);
}

TEST(SPHOutputs, EnergySeriesReadsWhatItWrites)
{
  const auto   dir = fresh_directory("elastosph_energy_csv_");
  EnergySeries written;
  written.add({0, 0.0, 1.0 / 3.0, 2.0 / 7.0, 0.0, 0.0});
  written.add({10, 0.125, 0.1, 1e-17, -3.5e-9, 2.0 / 3.0});
  std::filesystem::create_directories(dir);
  written.write_csv(dir + "/energy.csv");
  const EnergySeries read = EnergySeries::read_csv(dir + "/energy.csv");
  ASSERT_EQ(read.rows().size(), 2u);
  for (unsigned int k = 0; k < 2; ++k)
    {
      const auto &a = written.rows()[k], &b = read.rows()[k];
      EXPECT_EQ(a.step, b.step);
      EXPECT_EQ(a.time, b.time);
      EXPECT_EQ(a.kinetic, b.kinetic);
      EXPECT_EQ(a.strain, b.strain);
      EXPECT_EQ(a.load_work, b.load_work);
      EXPECT_EQ(a.absorbed, b.absorbed);
    }
  std::ofstream(dir + "/short.csv") << "header\n1,2,3\n";
  EXPECT_THROW(EnergySeries::read_csv(dir + "/short.csv"), std::runtime_error);
  EXPECT_THROW(EnergySeries::read_csv(dir + "/missing.csv"),
               std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(SPHOutputs, BlowUpStopsWithAMessageAndNoOutput)
{
  // Forced time step 1.5 x the bound: the run must stop early, name the
  // step, time and particle and the cause, and write nothing.
  const auto dir   = fresh_directory("elastosph_blow_");
  Scene      scene = read_scene_from_string(
    box_2d("subsection Boundary conditions\n set Fixed = 0, 1, 2, 3\n"
                " set Fixed displacement = 0; 0\nend\n"
                "subsection Time\n set End time = 200\nend\n",
           dir),
    "blow.prm");
  {
    const Domain<2> domain(scene);
    SPHSolver<2>    probe(scene, domain);
    scene.time.time_step       = 1.5 * probe.time_step_bound();
    scene.time.force_time_step = true;
  }
  const Domain<2>     domain(scene);
  SPHSolver<2>        solver(scene, domain);
  std::vector<double> u(2 * solver.discretization().n_particles(), 0.0);
  for (unsigned int i = 0; i < u.size(); ++i)
    u[i] = 1e-6 * ((i * 7919) % 13);
  solver.set_state(u, std::vector<double>(u.size(), 0.0));
  std::ostringstream log;
  try
    {
      solver.run(log);
      FAIL() << "no instability detected";
    }
  catch (const InstabilityError &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("at step"), std::string::npos) << msg;
      EXPECT_NE(msg.find("particle"), std::string::npos) << msg;
      EXPECT_NE(msg.find("time step"), std::string::npos) << msg;
    }
  EXPECT_FALSE(std::filesystem::exists(dir + "/sph/receivers.csv"));
  std::filesystem::remove_all(dir);
}
