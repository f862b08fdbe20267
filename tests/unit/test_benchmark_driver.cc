// The benchmark driver (elastosph --benchmark): configurations made from a
// sweep file, a quick sweep run end to end, bad sweeps refused before
// anything runs, and the shipped sweeps valid.
#include <elastosph/analysis/benchmark_driver.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/scene/scene.h>

#include "cli_test_tools.h"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

using namespace elastosph;

namespace
{
  const std::string lamb_scene =
    std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm";

  std::filesystem::path
  scratch(const std::string &name)
  {
    const auto dir =
      std::filesystem::temp_directory_path() /
      ("elastosph_bench_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
  }

  using elastosph_test::run_program;

  // dir/sweep.prm: a Benchmark section on the Lamb scene with @p body.
  std::filesystem::path
  write_sweep(const std::filesystem::path &dir, const std::string &body)
  {
    const auto file = dir / "sweep.prm";
    std::ofstream(file) << "subsection Benchmark\n set Scene = " << lamb_scene
                        << "\n"
                        << body << "end\n";
    return file;
  }

  // The sweep of write_sweep(@p dir, @p body), read and checked as the
  // driver does.
  BenchmarkParameters
  parse_sweep(const std::string &body, const std::filesystem::path &dir)
  {
    return read_sweep(write_sweep(dir, body).string());
  }

  // CSV rows as maps from the header's column names.
  std::vector<std::map<std::string, std::string>>
  read_csv(const std::filesystem::path &file)
  {
    std::ifstream                                   in(file);
    std::string                                     line;
    std::vector<std::string>                        header;
    std::vector<std::map<std::string, std::string>> rows;
    const auto split = [](const std::string &text) {
      std::vector<std::string> parts;
      std::stringstream        s(text);
      std::string              part;
      while (std::getline(s, part, ','))
        parts.push_back(part);
      return parts;
    };
    if (std::getline(in, line))
      header = split(line);
    while (std::getline(in, line))
      {
        const auto                         parts = split(line);
        std::map<std::string, std::string> row;
        for (unsigned int i = 0; i < header.size() && i < parts.size(); ++i)
          row[header[i]] = parts[i];
        rows.push_back(row);
      }
    return rows;
  }
} // namespace

TEST(BenchmarkDriver, ConfigurationsCarryTheirOverrides)
{
  const auto dir = scratch("configs");
  const auto sweep =
    parse_sweep(" set Overrides = Surface load/Time function = c6 bump\n"
                " set SPH runs = paper: 0.5, 0.25; consistent: 0.25\n"
                " set FEM runs = 4: 1\n set Ablation spacing = 0.5\n"
                " set Ablations = no filter, h 1.2\n",
                dir);
  const auto configs = sweep.configurations();
  ASSERT_EQ(configs.size(), 6u);
  EXPECT_EQ(configs[0].id(), "sph_paper_0.5");
  EXPECT_EQ(configs[2].id(), "sph_consistent_0.25");
  EXPECT_EQ(configs[3].id(), "sph_paper-no-filter_0.5");
  EXPECT_EQ(configs[5].id(), "fem_q4_1");
  // Each configuration is the base scene plus its overrides, read by the
  // scene parser itself.
  const Scene paper = read_scene(lamb_scene, configs[1].prm_lines());
  EXPECT_EQ(paper.sph.scheme, Scheme::paper);
  EXPECT_DOUBLE_EQ(paper.sph.particle_spacing, 0.25);
  EXPECT_DOUBLE_EQ(paper.sph.h(), 0.25); // the base ratio h / s = 1
  EXPECT_EQ(paper.surface_load.time_function, "c6 bump");
  EXPECT_FALSE(paper.output.plot);
  const Scene no_filter = read_scene(lamb_scene, configs[3].prm_lines());
  EXPECT_EQ(no_filter.sph.filter_coefficient, 0.0);
  const Scene wide = read_scene(lamb_scene, configs[4].prm_lines());
  EXPECT_DOUBLE_EQ(wide.sph.h(), 0.6);
  const Scene fem = read_scene(lamb_scene, configs[5].prm_lines());
  EXPECT_TRUE(fem.run_fem);
  EXPECT_FALSE(fem.run_sph);
  EXPECT_EQ(fem.fem.polynomial_degree, 4u);
}

// A variant's name says what runs, whatever the base scene sets: with a
// base scene of order 4, the highest-order closure and leapfrog, the plain
// 'summation by parts' is still the default (order 6, the optimised
// closure, the automatic integrator); before, all variants ran the base
// scene's order 4 under their own labels.
TEST(BenchmarkDriver, VariantsSetWhatTheirNamesSay)
{
  const auto dir  = scratch("variants");
  const auto base = dir / "base.prm";
  {
    std::ifstream in(lamb_scene);
    std::ofstream(base)
      << in.rdbuf()
      << "\nsubsection SPH\n set Summation by parts order = 4\n"
         " set Summation by parts closure = highest order\n"
         "end\nsubsection Time\n set Integrator = leapfrog\n"
         "end\n";
  }
  const auto configs =
    parse_sweep(" set Scene = " + base.string() +
                  "\n set SPH runs = summation by parts: 0.5; summation by "
                  "parts order 4: 0.5; summation by parts highest order: 0.5; "
                  "summation by parts leapfrog: 0.5; paper: 0.5\n"
                  " set FEM runs =\n",
                dir)
      .configurations();
  ASSERT_EQ(configs.size(), 5u);
  struct Expected
  {
    unsigned int order;
    SBPClosure   closure;
    Integrator   integrator;
  };
  const Expected expected[] = {
    {6, SBPClosure::optimised, Integrator::automatic},
    {4, SBPClosure::optimised, Integrator::automatic},
    {6, SBPClosure::highest_order, Integrator::automatic},
    {6, SBPClosure::optimised, Integrator::leapfrog}};
  for (unsigned int i = 0; i < 4; ++i)
    {
      const Scene scene = read_scene(base.string(), configs[i].prm_lines());
      EXPECT_EQ(scene.sph.scheme, Scheme::summation_by_parts) << i;
      EXPECT_EQ(scene.sph.sbp_order, expected[i].order) << configs[i].id();
      EXPECT_EQ(scene.sph.sbp_closure, expected[i].closure) << configs[i].id();
      EXPECT_EQ(scene.time.integrator, expected[i].integrator)
        << configs[i].id();
    }
  const Scene paper = read_scene(base.string(), configs[4].prm_lines());
  EXPECT_EQ(paper.time.integrator, Integrator::automatic);
  std::filesystem::remove_all(dir);
}

// The 'h 1.2' ablation runs at h = 1.2 spacings also on a base scene that
// leaves Smoothing length at its default (h = spacing); before, it ran at h
// = spacing under its label.
TEST(BenchmarkDriver, AblationSetsItsOwnSmoothingLength)
{
  const auto dir  = scratch("ablation_h");
  const auto base = dir / "base.prm";
  {
    std::ifstream in(lamb_scene);
    std::ofstream out(base);
    std::string   line;
    while (std::getline(in, line))
      if (line.find("Smoothing length") == std::string::npos)
        out << line << "\n";
  }
  const auto configs = parse_sweep(" set Scene = " + base.string() +
                                     "\n set SPH runs = paper: 0.5\n"
                                     " set FEM runs =\n"
                                     " set Ablation spacing = 0.5\n"
                                     " set Ablations = h 1.2\n",
                                   dir)
                         .configurations();
  ASSERT_EQ(configs.size(), 2u);
  const Scene plain = read_scene(base.string(), configs[0].prm_lines());
  EXPECT_DOUBLE_EQ(plain.sph.h(), 0.5);
  const Scene wide = read_scene(base.string(), configs[1].prm_lines());
  EXPECT_EQ(configs[1].variant, "paper h 1.2");
  EXPECT_DOUBLE_EQ(configs[1].h_over_spacing, 1.2);
  EXPECT_DOUBLE_EQ(wide.sph.h(), 0.6);
  std::filesystem::remove_all(dir);
}

TEST(BenchmarkDriver, QuickSweepWritesTheTable)
{
  const auto dir   = scratch("quick");
  const auto sweep = write_sweep(
    dir,
    " set Name = quick\n set Directory = " + dir.string() +
      "\n set Work directory = " + (dir / "runs").string() +
      "\n set Quick = true\n set Quick end time = 0.5\n"
      " set SPH runs = paper: 0.5, 0.25\n set FEM runs = 1: 1, 0.5\n");
  // Read from standard input ('-'), as a scene can be.
  std::ifstream      file(sweep);
  std::ostringstream text;
  text << file.rdbuf();
  const auto [status, output] = run_program("--benchmark -", text.str());
  ASSERT_EQ(status, 0) << output;
  const auto rows = read_csv(dir / "quick.csv");
  ASSERT_EQ(rows.size(), 2u) << output; // quick: the first resolutions
  EXPECT_TRUE(std::filesystem::exists(dir / "quick.md"));
  for (const auto &r : rows)
    {
      EXPECT_EQ(r.at("status"), "ok");
      const double setup = std::stod(r.at("setup_s")),
                   solve = std::stod(r.at("solve_s")),
                   total = std::stod(r.at("total_s"));
      EXPECT_GT(setup, 0);
      EXPECT_GE(total, setup + solve - 1e-6);
      EXPECT_GT(std::stod(r.at("peak_memory_mb")), 10.0);
      EXPECT_TRUE(std::isfinite(std::stod(r.at("err_centre"))));
      // The time step times the steps is the end time.
      EXPECT_NEAR(std::stod(r.at("dt")) * std::stod(r.at("n_steps")),
                  0.5,
                  1e-4);
    }
  // The counts are those of the lattice and the mesh: 15^3 particles,
  // 3 (7 + 1)^3 Q1 DoFs.
  EXPECT_EQ(rows[0].at("n_particles_or_dofs"), "3375");
  EXPECT_EQ(rows[1].at("n_particles_or_dofs"), "1536");
  // The peak memory is the run's own (its summary: VmHWM summed over its
  // ranks), not wait4's, which starts at the driver's size.
  const std::vector<std::string> ids = {"sph_paper_0.5", "fem_q1_1"};
  for (unsigned int i = 0; i < 2; ++i)
    {
      std::ifstream     in(dir / "runs" / ids[i] / "summary.json");
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      const auto        at = text.find("\"peak_memory_mb\": ");
      ASSERT_NE(at, std::string::npos) << text.substr(0, 300);
      EXPECT_NEAR(std::stod(rows[i].at("peak_memory_mb")),
                  std::stod(text.substr(at + 18)),
                  1e-4 * std::stod(text.substr(at + 18)));
    }
  // The table's error is the one the run itself wrote.
  std::ifstream errors(dir / "runs" / "sph_paper_0.5" / "errors.csv");
  ASSERT_TRUE(errors.good());
  std::string line, vz0;
  while (std::getline(errors, line))
    if (line.rfind("sph,0,vz,", 0) == 0)
      vz0 = line.substr(9, line.find(',', 9) - 9);
  ASSERT_FALSE(vz0.empty());
  EXPECT_NEAR(std::stod(rows[0].at("err_centre")), std::stod(vz0), 1e-5);
  // FEM ran on as many MPI ranks as SPH has threads (FEM ranks = 0), and
  // the markdown says so.
  const unsigned int ranks = BenchmarkParameters::sph_threads();
  std::ifstream      summary(dir / "runs" / "fem_q1_1" / "summary.json");
  const std::string  json((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"n_ranks\": " + std::to_string(ranks)),
            std::string::npos)
    << json.substr(0, 300);
  std::ifstream     md_file(dir / "quick.md");
  const std::string md((std::istreambuf_iterator<char>(md_file)),
                       std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("the FEM runs " + std::to_string(ranks) + " MPI rank(s)"),
            std::string::npos)
    << md;
  // One resolution per series: no (empty) table of observed orders.
  EXPECT_EQ(md.find("Observed orders"), std::string::npos) << md;
}

TEST(BenchmarkDriver, BadSweepStopsBeforeAnyRun)
{
  const auto dir        = scratch("bad");
  const auto sweep_with = [&](const std::string &body) {
    const auto sweep =
      write_sweep(dir,
                  " set Directory = " + (dir / "tables").string() +
                    "\n set Work directory = " + (dir / "runs").string() +
                    "\n" + body);
    return run_program("--benchmark " + sweep.string());
  };
  {
    // From standard input: its lines named as <stdin>'s.
    const auto [status, output] =
      run_program("--benchmark -",
                  "subsection Benchmark\n set Scene = " + lamb_scene +
                    "\n set Spacings = 0.5\nend\n");
    EXPECT_EQ(status, 1) << output;
    EXPECT_NE(output.find("<stdin>:3: no entry 'Spacings' in subsection "
                          "'Benchmark'"),
              std::string::npos)
      << output;
  }
  {
    const auto [status, output] = sweep_with(" set Ablations = no fliter\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'Ablations'"), std::string::npos) << output;
    EXPECT_NE(output.find("no fliter"), std::string::npos) << output;
    EXPECT_NE(output.find("no filter"), std::string::npos) << output;
    EXPECT_NE(output.find("sweep.prm:"), std::string::npos) << output;
  }
  {
    // 0.3 does not divide the box: the configuration is refused by the
    // scene's own check, before the first run starts.
    const auto [status, output] =
      sweep_with(" set SPH runs = paper: 0.5\n set FEM runs = 1: 0.3\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("fem_q1_0.3"), std::string::npos) << output;
    EXPECT_NE(output.find("Cell size"), std::string::npos) << output;
  }
  {
    const auto [status, output] =
      sweep_with(" set Receivers = 0, 0; 2, 0, 0\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'Receivers'"), std::string::npos) << output;
    EXPECT_NE(output.find("'0, 0'"), std::string::npos) << output;
  }
  {
    // Fine to coarse would give no observed orders.
    const auto [status, output] =
      sweep_with(" set SPH runs = paper: 0.25, 0.5\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'SPH runs'"), std::string::npos) << output;
    EXPECT_NE(output.find("must decrease"), std::string::npos) << output;
  }
  {
    // A bad override is quoted as the line added to the base scene (it was
    // named as a line of the base scene past its end).
    const auto [status, output] = sweep_with(
      " set Overrides = Time/End tme = 3\n set SPH runs = paper: 0.5\n"
      " set FEM runs =\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'set End tme = 3' (added to "), std::string::npos)
      << output;
    EXPECT_NE(output.find("did you mean 'End time'?"), std::string::npos)
      << output;
  }
  {
    // A variant of summation by parts on another scheme ran that scheme
    // under the variant's label.
    const auto [status, output] =
      sweep_with(" set SPH runs = paper highest order: 0.5\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'paper highest order'"), std::string::npos)
      << output;
  }
  {
    const auto [status, output] =
      sweep_with(" set SPH runs =\n set FEM runs =\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("nothing to run"), std::string::npos) << output;
  }
  {
    // An entry every configuration sets itself would be ignored.
    const auto [status, output] =
      sweep_with(" set Overrides = SPH/Smoothing length = 0.75\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("'Overrides'"), std::string::npos) << output;
    EXPECT_NE(output.find("SPH/Smoothing length"), std::string::npos) << output;
  }
  {
    const auto [status, output] = sweep_with(" set FEM runs = 9: 1\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("degree '9'"), std::string::npos) << output;
  }
  {
    // A misspelled entry: its subsection, the entries and a guess.
    const auto [status, output] = sweep_with(" set Nme = x\n");
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("no entry 'Nme' in subsection 'Benchmark'; did "
                          "you mean 'Name'?"),
              std::string::npos)
      << output;
  }
  {
    // A scene given as the sweep.
    const auto [status, output] = run_program("--benchmark " + lamb_scene);
    EXPECT_EQ(status, 1);
    EXPECT_NE(output.find("is not a sweep file"), std::string::npos) << output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
  EXPECT_FALSE(std::filesystem::exists(dir / "tables"));
}

// The sweep's own Receivers replace the scene's: every receiver's error is
// a column, 'err outside' is the worst of those after the first, and the
// markdown's observed orders are log(e_coarse / e_fine) / log 2 of them.
TEST(BenchmarkDriver, ReceiversAndObservedOrders)
{
  const auto dir   = scratch("orders");
  const auto sweep = write_sweep(
    dir,
    " set Name = orders\n set Directory = " + dir.string() +
      "\n set Work directory = " + (dir / "runs").string() +
      "\n set Overrides = Time/End time = 1.5; Surface load/Time function "
      "= c6 bump\n set Receivers = 0, 0, 0; 2, 0, 0; 1.5, 1.5, 0\n"
      " set SPH runs = summation by parts: 0.5, 0.25\n set FEM runs =\n");
  const auto [status, output] = run_program("--benchmark " + sweep.string());
  ASSERT_EQ(status, 0) << output;
  const auto rows = read_csv(dir / "orders.csv");
  ASSERT_EQ(rows.size(), 2u) << output;
  std::array<std::array<double, 3>, 2> e{};
  for (unsigned int k = 0; k < 2; ++k)
    {
      ASSERT_EQ(rows[k].count("err_receiver_2"), 1u);
      EXPECT_EQ(rows[k].count("err_receiver_3"), 0u);
      for (unsigned int i = 0; i < 3; ++i)
        e[k][i] = std::stod(rows[k].at("err_receiver_" + std::to_string(i)));
      EXPECT_DOUBLE_EQ(std::stod(rows[k].at("err_centre")), e[k][0]);
      EXPECT_DOUBLE_EQ(std::stod(rows[k].at("err_outside")),
                       std::max(e[k][1], e[k][2]));
      // The point (1.5, 1.5, 0) has its own error: it is not a copy.
      EXPECT_NE(e[k][1], e[k][2]);
    }
  std::ifstream     md(dir / "orders.md");
  std::stringstream text;
  text << md.rdbuf();
  const auto line_at = text.str().find("| sph | summation by parts | 0.5 -> "
                                       "0.25 |");
  ASSERT_NE(line_at, std::string::npos) << text.str();
  std::stringstream line(
    text.str().substr(line_at, text.str().find('\n', line_at) - line_at));
  std::vector<double> orders;
  std::string         cell;
  while (std::getline(line, cell, '|'))
    {
      char        *end   = nullptr;
      const double value = std::strtod(cell.c_str(), &end);
      if (end != cell.c_str() && cell.find("->") == std::string::npos)
        orders.push_back(value);
    }
  ASSERT_EQ(orders.size(), 4u) << text.str(); // r0, r1, r2, worst outside
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_NEAR(orders[i],
                std::log2(e[0][i] / e[1][i]),
                2e-3 * (1 + std::abs(orders[i])));
  EXPECT_DOUBLE_EQ(orders[3], std::min(orders[1], orders[2]));
}

// A run past Run time limit is stopped, its row says so, and the sweep
// goes on: 0.05 s is far below what any run takes (the program's dynamic
// loading alone takes about 0.4 s), so both runs, SPH and FEM (under
// mpirun when there is one), are stopped before they write a summary.
TEST(BenchmarkDriver, RunPastTheTimeLimitIsStopped)
{
  const auto dir   = scratch("limit");
  const auto sweep = write_sweep(
    dir,
    " set Name = limit\n set Directory = " + dir.string() +
      "\n set Work directory = " + (dir / "runs").string() +
      "\n set Run time limit = 0.05\n"
      " set SPH runs = summation by parts: 0.5\n set FEM runs = 1: 1\n");
  const auto [status, output] = run_program("--benchmark " + sweep.string());
  ASSERT_EQ(status, 0) << output;
  const auto rows = read_csv(dir / "limit.csv");
  ASSERT_EQ(rows.size(), 2u) << output;
  const std::vector<std::string> ids = {"sph_summation-by-parts_0.5",
                                        "fem_q1_1"};
  for (unsigned int i = 0; i < 2; ++i)
    {
      EXPECT_EQ(rows[i].at("status"), "timed out (limit 0.05 s)") << output;
      EXPECT_TRUE(std::isnan(std::stod(rows[i].at("err_centre"))));
      const auto run = dir / "runs" / ids[i];
      EXPECT_FALSE(std::filesystem::exists(run / "summary.json"));
      std::ifstream     log(run / "log.txt");
      const std::string text((std::istreambuf_iterator<char>(log)),
                             std::istreambuf_iterator<char>());
      EXPECT_NE(text.find("Stopped by the benchmark driver after"),
                std::string::npos)
        << text;
    }
}

// Every sweep file shipped in prm/benchmarks/ parses and each of its
// configurations passes the scene checks the driver makes before a run
// (so a sweep a user starts from the docs cannot stop halfway on input).
TEST(BenchmarkDriver, ShippedSweepsAreValid)
{
  const auto dir =
    std::filesystem::path(ELASTOSPH_SOURCE_DIR) / "prm" / "benchmarks";
  unsigned int n_sweeps = 0;
  for (const auto &entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".prm")
      {
        try
          {
            EXPECT_FALSE(
              read_sweep(entry.path().string()).configurations().empty())
              << entry.path();
          }
        catch (const InputError &e)
          {
            ADD_FAILURE() << e.what();
          }
        ++n_sweeps;
      }
  EXPECT_GE(n_sweeps, 3u);
}

// A 2D scene: its vertical velocity is v_y, and the table's errors are
// those of v_y (they were NaN when only v_z was looked for); a receiver
// whose window holds no exact signal (a point force, the window closing
// before the P wave arrives) has an undefined error, NaN in the table,
// and its run still counts as ok.
TEST(BenchmarkDriver, TwoDimensionalSweepAndUndefinedErrors)
{
  const auto dir   = scratch("twod");
  const auto scene = dir / "lamb_2d.prm";
  std::ofstream(scene)
    << "set Dimension = 2\nsubsection Geometry\n set Lower corner = -3.5, -7\n"
       " set Upper corner = 3.5, 0\nend\nsubsection Boundary conditions\n"
       " set Free = 3\n set Transmitting = 0, 1, 2\nend\nsubsection Surface "
       "load\n set Boundary id = 3\n set Center = 0, 0\n set Time function = "
       "c6 bump\nend\nsubsection Receivers\n set Points = 0, 0; 2, 0\nend\n";
  const auto sweep = dir / "sweep.prm";
  std::ofstream(sweep) << "subsection Benchmark\n set Scene = "
                       << scene.string()
                       << "\n set Name = twod\n set Directory = "
                       << dir.string()
                       << "\n set Work directory = " << (dir / "runs").string()
                       << "\n set Quick = true\n set Quick end time = 1\n"
                          " set Receivers = 0, 0; 1, 0\n"
                          " set SPH runs = summation by parts: 0.5\n"
                          " set FEM runs =\n set Ablations =\nend\n";
  const auto [status, output] = run_program("--benchmark " + sweep.string());
  ASSERT_EQ(status, 0) << output;
  auto rows = read_csv(dir / "twod.csv");
  ASSERT_EQ(rows.size(), 1u) << output;
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_TRUE(std::isfinite(std::stod(rows[0].at("err_centre"))));
  EXPECT_TRUE(std::isfinite(std::stod(rows[0].at("err_outside"))));

  // Point force, receiver 3 away: P arrives at 3 / sqrt(3) = 1.73 > 1.
  const auto sweep3 = write_sweep(
    dir,
    " set Name = point\n set Directory = " + dir.string() +
      "\n set Work directory = " + (dir / "runs3").string() +
      "\n set Quick = true\n set Quick end time = 1\n set Overrides = "
      "Surface load/Half width = 0\n set Receivers = 0.5, 0, 0; 3, 0, 0\n"
      " set SPH runs = summation by parts: 0.5\n set FEM runs =\n"
      " set Ablations =\n");
  const auto point = run_program("--benchmark " + sweep3.string());
  ASSERT_EQ(point.status, 0) << point.output;
  rows = read_csv(dir / "point.csv");
  ASSERT_EQ(rows.size(), 1u) << point.output;
  EXPECT_EQ(rows[0].at("status"), "ok");
  EXPECT_TRUE(std::isfinite(std::stod(rows[0].at("err_centre"))));
  EXPECT_TRUE(std::isnan(std::stod(rows[0].at("err_outside"))))
    << rows[0].at("err_outside");
  EXPECT_GT(std::stod(rows[0].at("n_particles_or_dofs")), 0.0);
}
