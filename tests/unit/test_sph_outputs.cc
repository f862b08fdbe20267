// Dirichlet particles follow g(x, t) exactly; snapshots are written as a
// .pvd series of VTU files with every particle and field (the values read
// back); a run that blows
// up stops with a message naming step, time and particle; the receiver
// files (CSV, HDF5 with its raw group) hold the raw and deconvolved traces.
#include <elastosph/base/exceptions.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/io/receiver_series.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_solver.h>

#include <deal.II/base/hdf5.h>

#include "sph_test_tools.h"
#include "vtu_test_tools.h"
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <tuple>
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
  // of the run, which leaves the solver at End time (until session 24 its
  // displacement was one step past it, its velocity not).
  const auto &x = solver.discretization().particles().position;
  EXPECT_EQ(solver.current_time(), 1.0);
  const double t       = 1.0;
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
  // The last one (t = End time) holds the solver's final state particle by
  // particle, in single precision (deal.II writes Float32): positions,
  // displacement, velocity and volume, read back by an independent decoder.
  const auto last      = elastosph_test::read_vtu(dir + "/sph/particles_2.vtu");
  const unsigned int n = solver.discretization().n_particles();
  ASSERT_EQ(last.n_points, n);
  ASSERT_EQ(last.points.values.size(), 3 * n);
  const std::vector<double> volume = solver.discretization().volume();
  double                    max_u = 0, max_v = 0;
  for (unsigned int i = 0; i < 2 * n; ++i)
    {
      max_u = std::max(max_u, std::abs(solver.displacement()[i]));
      max_v = std::max(max_v, std::abs(solver.velocity()[i]));
    }
  ASSERT_GT(max_u, 0.);
  for (const std::string field : {"displacement", "velocity", "volume"})
    ASSERT_EQ(last.point_data.count(field), 1u) << field;
  const auto &u = last.point_data.at("displacement");
  const auto &w = last.point_data.at("velocity");
  const auto &h = last.point_data.at("volume");
  ASSERT_EQ(u.n_components, 3u);
  ASSERT_EQ(w.values.size(), 3 * n);
  ASSERT_EQ(h.values.size(), n);
  double volume_sum = 0;
  for (unsigned int a = 0; a < n; ++a)
    {
      for (unsigned int d = 0; d < 2; ++d)
        {
          EXPECT_NEAR(last.points.values[3 * a + d], x[a][d], 1e-6);
          EXPECT_NEAR(u.values[3 * a + d],
                      solver.displacement()[2 * a + d],
                      1e-6 * max_u);
          EXPECT_NEAR(w.values[3 * a + d],
                      solver.velocity()[2 * a + d],
                      1e-6 * max_v);
        }
      EXPECT_EQ(last.points.values[3 * a + 2], 0.);
      EXPECT_EQ(u.values[3 * a + 2], 0.);
      EXPECT_NEAR(h.values[a], volume[a], 1e-7 * volume[a]);
      volume_sum += h.values[a];
    }
  // The volumes (the SBP norm) integrate the 2 x 1 box.
  EXPECT_NEAR(volume_sum, 2.0, 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sph/receivers.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sph/energy.csv"));
  std::filesystem::remove_all(dir);
}

namespace
{
  // Scenes whose energy balance must close: with a volume-symmetric
  // operator the rows of energy.csv are the step's discrete invariant, so
  // kinetic + strain - work + absorbed keeps its initial value to round-off
  // (doc/theory.md, "The discrete energy balance").
  struct BalanceCase
  {
    const char *name;
    int         dim;
    const char *prm;
  };

  const BalanceCase balance_cases[] = {
    // The bottom face shaken by g = (0, 0.01 sin(3t) x), the others
    // transmitting: the reactions' work and the dashpots' dissipation.
    {"shaken",
     2,
     "subsection Boundary conditions\n set Fixed = 2\n"
     " set Fixed displacement = 0; 0.01*sin(3*t)*x\n"
     " set Transmitting = 0, 1, 3\nend\n"},
    // The same with g(0) != 0: the fixed rows start on g (u^0 = g(0),
    // v^{-1/2} from g(-dt)); before session 17 they started at rest and
    // jumped to g in the first step, energy from nowhere.
    {"shaken_from_an_offset",
     2,
     "subsection Boundary conditions\n set Fixed = 2\n"
     " set Fixed displacement = 0; 0.01*cos(3*t)*x\n"
     " set Transmitting = 0, 1, 3\nend\n"},
    // A smooth pulse on the top face, a damping layer in front of the
    // transmitting faces: the load's work (with L applied to it by the
    // fourth-order step), the layer's springs and dissipation.
    {"loaded_layer",
     2,
     "subsection Boundary conditions\n set Transmitting = 0, 1, 2\n"
     " set Damping layer width = 0.5\nend\n"
     "subsection Surface load\n set Boundary id = 3\n set Center = 1, 1\n"
     " set Half width = 0.25\n set Time function = c6 bump\n"
     " set Pulse duration = 1\nend\n"},
    // The 3D default (order 6, optimised closure) on a Lamb-like box.
    {"lamb_3d",
     3,
     "subsection Boundary conditions\n set Transmitting = 0, 1, 2, 3, 4\n"
     "end\n"
     "subsection Surface load\n set Boundary id = 5\n set Center = 1, 1, 2\n"
     " set Half width = 0.5\n set Time function = c6 bump\n"
     " set Pulse duration = 1\nend\n"},
  };

  class EnergyBalance
    : public ::testing::TestWithParam<std::tuple<BalanceCase, const char *>>
  {};

  template <int dim>
  void
  run_balance_case(const std::string &prm, const std::string &dir)
  {
    const Scene        scene = read_scene_from_string(prm, "balance.prm");
    const Domain<dim>  domain(scene);
    SPHSolver<dim>     solver(scene, domain);
    std::ostringstream log;
    solver.run(log);
  }
} // namespace

TEST_P(EnergyBalance, ClosesToRoundOff)
{
  // Over t in [0, 3] the drift of kinetic + strain - work + absorbed stays
  // below 1e-12 of the largest energy (measured 1e-15 to 5e-15). Before
  // session 14 the rows held the energy at t_n itself, which the step does
  // not conserve: the shaken box drifted by 5.5 % (leapfrog) and 13 %
  // (fourth order) of its largest energy.
  const auto &[c, integrator] = GetParam();
  const auto  dir             = fresh_directory("elastosph_balance_");
  std::string prm             = std::string(c.prm) +
                    "subsection Time\n set End time = 3\n"
                    " set Integrator = " +
                    integrator +
                    "\nend\n"
                    "subsection Output\n set Energy interval = 1\nend\n";
  if (c.dim == 2)
    {
      prm = box_2d(prm, dir);
      run_balance_case<2>(prm, dir);
    }
  else
    {
      prm = "subsection Geometry\n set Lower corner = 0, 0, 0\n"
            " set Upper corner = 2, 2, 2\nend\n"
            "subsection SPH\n set Particle spacing = 0.125\nend\n"
            "subsection Receivers\n set Points = 1, 1, 1\nend\n"
            "subsection Output\n set Directory = " +
            dir + "\n set Plot = false\nend\n" + prm;
      run_balance_case<3>(prm, dir);
    }
  const EnergySeries series = EnergySeries::read_csv(dir + "/sph/energy.csv");
  const auto        &rows   = series.rows();
  ASSERT_GT(rows.size(), 10u);
  double e_max = 0, drift = 0, work = 0, absorbed = 0;
  for (const auto &row : rows)
    {
      e_max    = std::max(e_max, row.total());
      drift    = std::max(drift, std::abs(row.balance() - rows[0].balance()));
      work     = std::max(work, std::abs(row.load_work));
      absorbed = std::max(absorbed, row.absorbed);
    }
  std::cout << "[measured] " << c.name << ", " << integrator
            << ": energy balance drift " << drift / e_max
            << " of the largest energy " << e_max << " (work " << work
            << ", absorbed " << absorbed << ")\n";
  // Each scene exchanges energy through its boundaries: the balance is not
  // trivially zero.
  EXPECT_GT(e_max, 1e-6);
  EXPECT_GT(work, 0.5 * e_max);
  EXPECT_GT(absorbed, 0.01 * e_max);
  EXPECT_LT(drift, 1e-12 * e_max);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(SPHOutputs,
                         EnergyBalance,
                         ::testing::Combine(::testing::ValuesIn(balance_cases),
                                            ::testing::Values("leapfrog",
                                                              "fourth order")),
                         [](const auto &info) {
                           std::string name =
                             std::string(std::get<0>(info.param).name) + "_" +
                             std::get<1>(info.param);
                           std::replace(name.begin(), name.end(), ' ', '_');
                           return name;
                         });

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

TEST(SPHOutputs, ReceiverFilesHoldTheTraces)
{
  // The paper's scheme deconvolves its output (eq. 34-35): receivers.csv
  // and the HDF5 datasets hold the sharpened traces, receivers_raw.csv and
  // the HDF5 group "raw" the raw ones. At the last sample (t = End time) a
  // receiver on particle c reads (u_c - alpha_c sum_{b != c} W_cb V_b u_b)
  // / (alpha_c W(0) V_c), computed here from the field by brute force.
  const auto  dir = fresh_directory("elastosph_receiver_files_");
  const Scene scene =
    elastosph_test::paper_scene("subsection Time\n set End time = 1.5\nend\n"
                                "subsection Output\n set Directory = " +
                                dir + "\n set Plot = false\nend\n");
  ASSERT_TRUE(scene.sph.deconvolution);
  const Domain<3>    domain(scene);
  SPHSolver<3>       solver(scene, domain);
  std::ostringstream log;
  solver.run(log);
  const auto sharp = solver.traces(true), raw = solver.traces(false);
  const auto sharp_csv =
    ReceiverSeries<3>::read_csv(dir + "/sph/receivers.csv");
  const auto raw_csv =
    ReceiverSeries<3>::read_csv(dir + "/sph/receivers_raw.csv");
  dealii::HDF5::File h5(dir + "/sph/receivers.h5",
                        dealii::HDF5::File::FileAccessMode::open);
  const auto velocity = h5.open_dataset("velocity").read<std::vector<double>>();
  const auto raw_velocity =
    h5.open_group("raw").open_dataset("velocity").read<std::vector<double>>();
  const auto displacement =
    h5.open_dataset("displacement").read<std::vector<double>>();
  ASSERT_EQ(sharp.n_receivers(), 2u);
  ASSERT_EQ(sharp_csv.n_times(), sharp.n_times());
  ASSERT_EQ(raw_csv.n_times(), sharp.n_times());
  ASSERT_EQ(velocity.size(), 2 * sharp.n_times() * 3);
  double differ = 0, size = 0;
  for (unsigned int r = 0; r < 2; ++r)
    for (unsigned int k = 0; k < sharp.n_times(); ++k)
      for (unsigned int d = 0; d < 3; ++d)
        {
          // Written with max_digits10: read back exactly.
          EXPECT_EQ(sharp_csv.velocity(r, k)[d], sharp.velocity(r, k)[d]);
          EXPECT_EQ(sharp_csv.displacement(r, k)[d],
                    sharp.displacement(r, k)[d]);
          EXPECT_EQ(raw_csv.velocity(r, k)[d], raw.velocity(r, k)[d]);
          const std::size_t i = (r * sharp.n_times() + k) * 3 + d;
          EXPECT_EQ(velocity[i], sharp.velocity(r, k)[d]);
          EXPECT_EQ(displacement[i], sharp.displacement(r, k)[d]);
          EXPECT_EQ(raw_velocity[i], raw.velocity(r, k)[d]);
          differ =
            std::max(differ,
                     std::abs(sharp.velocity(r, k)[d] - raw.velocity(r, k)[d]));
          size = std::max(size, std::abs(raw.velocity(r, k)[d]));
        }
  EXPECT_GT(differ, 0.01 * size);

  // The run's state has moved one step past End time (its v^n needs the
  // next half step): the field at End time from a second solver's steps.
  SPHSolver<3> stepper(scene, domain);
  while (stepper.current_time() < 1.5 - 1e-9)
    stepper.advance(false);
  const auto        &disc = stepper.discretization();
  const auto        &x    = disc.particles().position;
  const auto        &u    = stepper.displacement();
  const double       W0   = disc.kernel().value(0.0);
  const unsigned int last = sharp.n_times() - 1;
  EXPECT_NEAR(sharp.times()[last], 1.5, 1e-12);
  for (unsigned int r = 0; r < 2; ++r)
    {
      const dealii::Point<3> p(r == 0 ? 0.0 : 2.0, 0, 0);
      unsigned int           c = 0;
      while (c < disc.n_particles() && x[c].distance(p) > 1e-12)
        ++c;
      ASSERT_LT(c, disc.n_particles()) << "no particle at receiver " << r;
      const double alpha = disc.alpha()[c];
      for (unsigned int d = 0; d < 3; ++d)
        {
          double s = u[3 * c + d];
          for (unsigned int b = 0; b < disc.n_particles(); ++b)
            if (b != c)
              s -= alpha * disc.kernel().value(x[c].distance(x[b])) *
                   disc.volume()[b] * u[3 * b + d];
          const double expected = s / (alpha * W0 * disc.volume()[c]);
          EXPECT_NEAR(sharp.displacement(r, last)[d],
                      expected,
                      1e-12 * (std::abs(expected) + 1e-3))
            << "receiver " << r << ", component " << d;
          EXPECT_NEAR(raw.displacement(r, last)[d], u[3 * c + d], 1e-15)
            << "receiver " << r << ", component " << d;
        }
    }
  std::filesystem::remove_all(dir);
}

// read_csv takes each receiver's position from its own rows and refuses
// series whose receivers have different sample times; an HDF5 file without
// receivers says so in its `receivers` attribute.
TEST(SPHOutputs, ReceiverFilesReadBackRobustly)
{
  const auto dir = fresh_directory("elastosph_series_");
  std::filesystem::create_directories(dir);
  const std::string header = "receiver,x,y,t,ux,uy,vx,vy\n";
  {
    std::ofstream(dir + "/reordered.csv")
      << header << "1,2,0,0,0,0,0,0\n1,2,0,0.5,1,2,3,4\n"
      << "0,1,-1,0,0,0,0,0\n0,1,-1,0.5,5,6,7,8\n";
    const auto series = ReceiverSeries<2>::read_csv(dir + "/reordered.csv");
    ASSERT_EQ(series.n_receivers(), 2u);
    EXPECT_EQ(series.positions()[0], dealii::Point<2>(1, -1));
    EXPECT_EQ(series.positions()[1], dealii::Point<2>(2, 0));
    EXPECT_EQ(series.velocity(0, 1)[1], 8.0);
    EXPECT_EQ(series.velocity(1, 1)[1], 4.0);
  }
  {
    std::ofstream(dir + "/misaligned.csv")
      << header << "0,1,-1,0,0,0,0,0\n0,1,-1,0.5,5,6,7,8\n"
      << "1,2,0,0,0,0,0,0\n1,2,0,0.6,1,2,3,4\n";
    try
      {
        ReceiverSeries<2>::read_csv(dir + "/misaligned.csv");
        ADD_FAILURE() << "misaligned times were read";
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find(
                    "receiver 1 has sample 1 at t = 0.6, receiver 0 at t = "
                    "0.5"),
                  std::string::npos)
          << e.what();
      }
  }
  {
    // Receiver 0 without rows is not an empty series.
    std::ofstream(dir + "/missing.csv")
      << header << "1,2,0,0,0,0,0,0\n1,2,0,0.5,1,2,3,4\n";
    EXPECT_THROW(ReceiverSeries<2>::read_csv(dir + "/missing.csv"),
                 std::runtime_error);
  }
  {
    ReceiverSeries<3> none;
    none.add_sample(0.0, {}, {});
    none.add_sample(0.1, {}, {});
    none.write_hdf5(dir + "/none.h5");
    dealii::HDF5::File h5(dir + "/none.h5",
                          dealii::HDF5::File::FileAccessMode::open);
    EXPECT_EQ(h5.get_attribute<unsigned int>("receivers"), 0u);
    EXPECT_EQ(h5.get_attribute<int>("dimension"), 3);
    EXPECT_EQ(h5.open_dataset("time").read<std::vector<double>>().size(), 2u);
  }
  std::filesystem::remove_all(dir);
}
