// The program on real scene files: bad input gives a message that names
// the entry, line and value, a non-zero exit, and no output; the parameter
// reference in doc/ is what --print-parameters prints.
#include <elastosph/base/text.h>
#include <elastosph/io/receiver_series.h>

#include "cli_test_tools.h"
#include "vtu_test_tools.h"
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace
{
  using Result = elastosph_test::ProgramResult;

  Result
  run(const std::string &args, const std::string &input = "")
  {
    return elastosph_test::run_program(args, input);
  }

  std::string
  scene_with(const std::string &lines)
  {
    std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
    std::ostringstream text;
    text << in.rdbuf() << "\n" << lines;
    return text.str();
  }

  void
  expect_error(const std::string &lines, const std::vector<std::string> &words)
  {
    const auto out_dir = std::filesystem::temp_directory_path() /
                         ("elastosph_cli_out_" + std::to_string(::getpid()));
    std::filesystem::remove_all(out_dir);
    const auto r =
      run("-",
          scene_with("subsection Output\n set Directory = " + out_dir.string() +
                     "\nend\n" + lines));
    // 1: a bad scene (not a crash, nor a failure of the run).
    EXPECT_EQ(r.status, 1) << lines << r.output;
    for (const auto &w : words)
      EXPECT_NE(r.output.find(w), std::string::npos)
        << "'" << w << "' missing in: " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out_dir))
      << "a failed run wrote " << out_dir;
  }
} // namespace

TEST(CommandLine, ValidatePaperScene)
{
  const auto r =
    run("--validate " + std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d.prm");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("3375 real particles"), std::string::npos)
    << r.output;
  for (unsigned int id = 0; id < 6; ++id)
    EXPECT_NE(r.output.find("boundary id " + std::to_string(id) +
                            ": 225 particles"),
              std::string::npos)
      << r.output;
}

TEST(CommandLine, EveryShippedSceneValidates)
{
  for (const char *scene : {"lamb_3d_paper.prm",
                            "lamb_3d_compare.prm",
                            "lamb_3d_fem.prm",
                            "lamb_3d_point.prm"})
    {
      const auto r = run("--validate " + std::string(ELASTOSPH_SOURCE_DIR) +
                         "/prm/" + scene);
      EXPECT_EQ(r.status, 0) << scene << ": " << r.output;
      EXPECT_NE(r.output.find("Scene is valid."), std::string::npos) << scene;
    }
  // Points per wavelength of the pulse (c_R = 0.919 c_s at nu = 1/4, T = 2):
  // the shipped spacing 0.5 and Q2 cells of 0.5 get 3.7 and 7.4, the first
  // with the note on what that costs; at spacing 0.25 no note.
  const std::string compare =
    std::string(ELASTOSPH_SOURCE_DIR) + "/prm/lamb_3d_compare.prm";
  const auto coarse = run("--validate " + compare);
  EXPECT_NE(coarse.output.find(
              "pulse: Rayleigh wavelength c_R T = 1.84, 3.7 particle spacings "
              "(SPH), 7.4 node spacings (FEM Q2)\n  Note: under 6 points per "
              "wavelength"),
            std::string::npos)
    << coarse.output;
  std::ifstream      file(compare);
  std::ostringstream text;
  text << file.rdbuf()
       << "subsection SPH\n set Particle spacing = 0.25\nend\n"
          "subsection FEM\n set Cell size = 0.5\nend\n";
  const auto fine = run("--validate -", text.str());
  EXPECT_NE(fine.output.find("7.4 particle spacings (SPH), 7.4 node spacings"),
            std::string::npos)
    << fine.output;
  EXPECT_EQ(fine.output.find("Note: under 6"), std::string::npos)
    << fine.output;
  // The Ricker's peak period is T / 2: half the wavelength.
  const auto ricker =
    run("--validate -",
        text.str() + "subsection Surface load\n set Time function = ricker\n"
                     "end\n");
  EXPECT_NE(ricker.output.find(
              "pulse: Rayleigh wavelength c_R T / 2 = 0.919, "
              "3.7 particle spacings (SPH), 3.7 node spacings"),
            std::string::npos)
    << ricker.output;
  // Why the SPH's step is well below its bound (as the run says).
  EXPECT_NE(coarse.output.find("steps (the step follows the load's pulse: at "
                               "most Pulse duration / 32)"),
            std::string::npos)
    << coarse.output;
}

TEST(CommandLine, MisspelledEntryNamesEntryAndLine)
{
  const auto r = run("--validate -", "set Dimension = 3\nset Densty = 1\n");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("<stdin>:2: no entry 'Densty' at the top level"),
            std::string::npos)
    << r.output;
  // In a subsection: named, with what is declared there and a guess.
  const auto time = run("--validate -",
                        "set Dimension = 3\nsubsection Time\n"
                        " set End tme = 2\nend\n");
  EXPECT_EQ(time.status, 1);
  for (const std::string w :
       {"<stdin>:3: no entry 'End tme' in subsection 'Time'; did you mean "
        "'End time'?",
        "Entries here: ",
        "Safety factor"})
    EXPECT_NE(time.output.find(w), std::string::npos) << time.output;
  // Two spaces in a name read as another name; the guess shows the one.
  const auto spaces =
    run("--validate -", "subsection SPH\n set Particle  spacing = 0.5\nend\n");
  EXPECT_NE(spaces.output.find("no entry 'Particle  spacing' in subsection "
                               "'SPH'; did you mean 'Particle spacing'?"),
            std::string::npos)
    << spaces.output;
  // A misspelled subsection, with the subsections there.
  const auto section = run("--validate -", "subsection Tme\nend\n");
  EXPECT_EQ(section.status, 1);
  EXPECT_NE(section.output.find("<stdin>:1: no subsection 'Tme' at the top "
                                "level; did you mean 'Time'? Subsections "
                                "here: "),
            std::string::npos)
    << section.output;
  // A sweep file run as a scene: the way to run it, and a full stop where
  // no guess follows.
  const auto sweep = run("--validate -", "subsection Benchmark\nend\n");
  EXPECT_EQ(sweep.status, 1);
  EXPECT_NE(sweep.output.find("no subsection 'Benchmark' at the top level (a "
                              "file with subsection 'Benchmark' is a sweep: "
                              "run it with elastosph --benchmark). "
                              "Subsections here: "),
            std::string::npos)
    << sweep.output;
  // Other refusals keep deal.II's own words, not a wrong diagnosis.
  const auto no_value =
    run("--validate -", "subsection Time\n set End time\nend\n");
  EXPECT_EQ(no_value.status, 1);
  EXPECT_EQ(no_value.output.find("is not allowed"), std::string::npos)
    << no_value.output;
  EXPECT_NE(no_value.output.find("Invalid format of 'set'"), std::string::npos)
    << no_value.output;
  // A value its pattern refuses: entry, subsection and what is allowed.
  const auto value =
    run("--validate -", "subsection SPH\n set Particle spacing = -0.5\nend\n");
  EXPECT_EQ(value.status, 1);
  EXPECT_NE(value.output.find("<stdin>:2: entry 'Particle spacing' in "
                              "subsection 'SPH': '-0.5' is not allowed; "
                              "allowed: "),
            std::string::npos)
    << value.output;
}

TEST(CommandLine, BadInputFailsWithoutOutput)
{
  expect_error("subsection Materal\nend\n", {"Materal"});
  expect_error("subsection Material\n set Density = -1\nend\n",
               {"Density", "'-1' is not allowed; allowed: a number > 0."});
  expect_error("subsection Material\n set Lame mu = 0\nend\n",
               {"Lame mu", "'0' is not allowed; allowed: a number > 0."});
  expect_error("subsection Time\n set Safety factor = 0\nend\n",
               {"Safety factor", "allowed: a number in (0, 1]."});
  // A box FEM mesh past the Gmsh meshes' 2e7-cell cap is refused before
  // anything is allocated (p4est aborted with exit 134 under a 4 GB limit).
  expect_error("set Methods = fem\nsubsection FEM\n set Cell size = 0.02\n"
               "end\n",
               {"Cell size",
                "0.02 gives 42875000 FEM cells, more than the 20000000 "
                "allowed; use at least 0.026"});
  // 8e9 steps would wrap the step counters (and take days).
  expect_error("subsection Time\n set Time step = 1e-9\nend\n",
               {"Time step",
                "1e-09 takes 8000000000 steps to End time 8; at most 1e9"});
  expect_error("subsection Material\n set Lame lambda = -1\nend\n",
               {"Lame lambda", "'-1' is not allowed; allowed: a number >= 0."});
  expect_error("subsection Surface load\n set Amplitude = abc\nend\n",
               {"Amplitude", "'abc' is not allowed; allowed: a number."});
  expect_error("subsection Surface load\n set Pulse duration = 0\nend\n",
               {"Pulse duration",
                "'0' is not allowed; allowed: a number > 0."});
  // A list of the wrong length, in the form of every other message.
  expect_error("subsection Geometry\n set Lower corner = -3.5, -7\nend\n",
               {"entry 'Lower corner' in subsection 'Geometry': '-3.5, -7' "
                "has 2 components"});
  // A mesh refined past the cell cap: refused before it is refined, with
  // the smallest spacing it allows (l_shape.msh: 3 unit cells, 11 levels).
  expect_error("set Dimension = 2\nsubsection Geometry\n set Shape = gmsh\n"
               " set Mesh file = " +
                 std::string(ELASTOSPH_SOURCE_DIR) +
                 "/tests/data/l_shape.msh\nend\nsubsection SPH\n"
                 " set Particle spacing = 1e-4\nend\n"
                 "subsection Surface load\n set Center = 0, 1\nend\n"
                 "subsection Receivers\n set Points = 0, 1.5\nend\n",
               {"Particle spacing",
                "0.0001 needs more than 2e7 cells on this mesh; the smallest "
                "spacing it allows is 0.00048828125."});
  expect_error("subsection Output\n set Snapshot interval = 20\nend\n",
               {"Snapshot interval", "20", "End time"});
  expect_error("subsection SPH\n set Kernel = gauss\nend\n",
               {"Kernel",
                "gauss",
                "allowed: one of cubic spline, quintic spline, wendland c2"});
  expect_error("subsection SPH\n set Particle spacing = 0.3\n"
               " set Smoothing length = 0.3\nend\n",
               {"Particle spacing", "0.3", "7 / n"});
  // On a 10 x 8 box the suggestion divides both sides (10/35 = 8/28).
  expect_error("set Dimension = 2\nsubsection Geometry\n"
               " set Lower corner = 0, 0\n set Upper corner = 10, 8\nend\n"
               "subsection SPH\n set Particle spacing = 0.3\nend\n"
               "subsection Surface load\n set Boundary id = 3\n"
               " set Center = 5, 8\nend\n"
               "subsection Boundary conditions\n set Free = 3\n"
               " set Transmitting = 0, 1, 2\nend\n"
               "subsection Receivers\n set Points = 5, 8\nend\n",
               {"Particle spacing", "divides every side too, e.g. 0.285714"});
  expect_error("subsection Boundary conditions\n set Free = 1\nend\n",
               {"Transmitting", "boundary id 1", "Free"});
  expect_error("subsection Boundary conditions\n set Transmitting = 0, 7\n"
               "end\n",
               {"Transmitting", "boundary id 7", "does not exist"});
  expect_error("subsection Receivers\n set Points = 0, 0, 1\nend\n",
               {"Points", "(0, 0, 1)", "outside the domain"});
  expect_error("subsection Receivers\n set Points = 0, 0\nend\n",
               {"Points", "2 components"});
  expect_error("subsection Surface load\n set Boundary id = 4\nend\n",
               {"Surface load", "Boundary id", "transmitting"});
  expect_error("subsection Geometry\n set Upper corner = -4, 3.5, 0\nend\n",
               {"Upper corner", "-4"});
  // The corner the scene sets last is the one named, with its line (the
  // line count follows keywords in any case, as the ParameterHandler takes
  // them).
  expect_error("SUBSECTION Geometry\n SET Lower corner = 5, -3.5, -7\nEND\n",
               {"entry 'Lower corner'", "(5)", "must be smaller"});
  expect_error("SUBSECTION Material\n SET Density = 0\nEND\n",
               {"entry 'Density'", "<stdin>:6"});
  expect_error("subsection Geometry\n set Shape = gmsh\n set Mesh file = "
               "nothere.msh\nend\n",
               {"Mesh file", "nothere.msh"});
  expect_error("set Methods = sph, xfem\n", {"Methods", "xfem"});
  expect_error("subsection SPH\n set Scheme = paper\n set Stabilization = "
               "0.3\nend\n",
               {"Stabilization", "0.3", "Scheme = consistent"});
  expect_error("subsection Receivers\n set Surface times = 2, 9\nend\n",
               {"Surface times", "9", "End time = 8"});
  expect_error("subsection SPH\n set Scheme = consistent\n set Smoothing "
               "length = 0.75\nend\n",
               {"Smoothing length", "0.75", "1.5", "Allow unstable settings"});
  expect_error("subsection Geometry\n set Particle jitter = 0.5\nend\n",
               {"Particle jitter", "0.5", "[0, 0.45]"});
  expect_error("subsection Geometry\n set Particle jitter = 0.1\n set Shape = "
               "gmsh\n set Mesh file = x.msh\nend\n",
               {"Particle jitter", "Shape = box"});
  expect_error("subsection SPH\n set Scheme = paper\n set Kernel = quintic "
               "spline\nend\n",
               {"Kernel",
                "quintic spline",
                "Scheme = paper",
                "growth rate",
                "Allow unstable settings"});
  expect_error("subsection SPH\n set Scheme = paper\nend\nsubsection "
               "Material\n set Lame lambda = 49\nend\n",
               {"Lame lambda",
                "Poisson ratio 0.49",
                "indefinite",
                "Allow unstable settings"});
  expect_error("subsection SPH\n set Virtual layers = 1\nend\n",
               {"Virtual layers", "Scheme = paper"});
  expect_error("subsection SPH\n set Filter coefficient = 2\nend\n",
               {"Filter coefficient", "'2'", "[0, 1]"});
  expect_error("subsection Traction\n set Boundary ids = 5\n"
               " set Expression = 0; 0; sin(\nend\n",
               {"Expression", "sin("});
  expect_error("subsection SPH\n set Scheme = paper\nend\nsubsection Time\n"
               " set Integrator = fourth order\nend\n",
               {"Integrator", "fourth order", "real spectrum", "leapfrog"});
  // Found only by the FEM's set-up, after SPH's: still nothing written.
  expect_error("set Methods = sph, fem\nsubsection FEM\n set Cell size = 1\n"
               "end\nsubsection Time\n set Time step = 0.25\nend\n",
               {"Time step", "0.25", "FEM stability bound"});
  expect_error("set Methods = sph, fem\nsubsection FEM\n set Polynomial "
               "degree = 7\nend\n",
               {"Polynomial degree", "7", "allowed: an integer from 1 to 6."});
  expect_error("subsection Surface load\n set Half width = 0\nend\n",
               {"Points", "(0, 0, 0)", "point force", "singular"});
  expect_error("subsection Surface load\n set Center = 0, 0, -3\nend\n",
               {"Center", "(0, 0, -3)", "not on the loaded face", "z = 0"});
  // Kernel sums without neighbours (support 0.4 < spacing 0.5), and the
  // consistent scheme's moment matrix with fewer stencil points than the
  // 10 quadratic monomials (support 0.6 < diagonal 0.71), both found by
  // --validate.
  expect_error("subsection SPH\n set Scheme = paper\n set Smoothing length = "
               "0.2\nend\n",
               {"Smoothing length", "0.2", "support radius 0.4", "spacing"});
  expect_error("subsection SPH\n set Scheme = consistent\n set Smoothing "
               "length = 0.3\nend\n",
               {"Smoothing length",
                "0.3",
                "Scheme = consistent",
                "diagonal neighbours",
                "quadratic monomials"});
  // A step that would skip most of the load's pulse.
  expect_error("subsection Surface load\n set Pulse duration = 0.1\nend\n"
               "subsection Time\n set Time step = 0.05\nend\n",
               {"Time step", "0.05", "Pulse duration 0.1", "0.025"});
  // The default Interval (0.02) on a run shorter than it: every step, not
  // an error against an entry the scene never set.
  {
    std::string text = scene_with("subsection Time\n set End time = 0.01\n"
                                  " set Time step = 0.005\nend\n");
    const auto  at   = text.find("set Interval");
    ASSERT_NE(at, std::string::npos);
    text.erase(at, text.find('\n', at) - at);
    const auto short_run = run("--validate -", text);
    EXPECT_EQ(short_run.status, 0) << short_run.output;
  }
  // --validate finds it too (it called such scenes valid).
  const auto pulse =
    run("--validate -",
        scene_with("subsection Surface load\n set Pulse duration = 0.1\nend\n"
                   "subsection Time\n set Time step = 0.05\nend\n"));
  EXPECT_EQ(pulse.status, 1) << pulse.output;
  EXPECT_NE(pulse.output.find("Pulse duration 0.1"), std::string::npos)
    << pulse.output;
  // strtod reads nan and inf, which every range check passes.
  expect_error("subsection Surface load\n set Center = 0, 0, nan\nend\n",
               {"Center", "nan", "not a finite number"});
  expect_error("subsection Receivers\n set Interval = 9\nend\n",
               {"Interval", "9", "End time 8", "only the state at t = 0"});
  expect_error("subsection Traction\n set Boundary ids = 5\n"
               " set Expression = 0; 0; sqrt(-1-t)\nend\n",
               {"Expression", "component 2", "not finite", "t = 0"});
  // Non-finite only at t = 0.5 (a step of the run): found while stepping,
  // and the run's outputs go with the failure.
  expect_error("subsection Traction\n set Boundary ids = 5\n"
               " set Expression = 0; 0; 1/(t-0.5)\nend\n"
               "subsection Time\n set End time = 1\nend\n",
               {"Expression", "1/(t-0.5)", "not finite", "t = 0.5"});
  // The same for a Fixed displacement (SPH blamed the step for its NaN:
  // "unstable", exit 3).
  expect_error("subsection Boundary conditions\n set Transmitting = 0, 1, 2, 3"
               "\n set Fixed = 4\n set Fixed displacement = 0; 0; "
               "1/(t-0.5)\nend\nsubsection Time\n set End time = 1\nend\n",
               {"Fixed displacement", "component 2", "not finite", "t = 0.5"});
  // 1793^2 x 897 points: a 32-bit count wrapped before.
  expect_error("subsection SPH\n set Particle spacing = 0.00390625\n"
               " set Smoothing length = 0.00390625\nend\n",
               {"Particle spacing", "0.00390625", "2e8"});
  expect_error("subsection Output\n set Directory = " +
                 std::string(ELASTOSPH_SOURCE_DIR) +
                 "/README.md/out\nend\nsubsection Time\n set End time = "
                 "1\nend\n",
               {"Directory", "README.md/out", "cannot be created"});
  // --validate refuses what the run would: a folder where none can be
  // made, though access() says writable to root (/proc), and leaves no
  // trace in a good one.
  const auto proc = run("--validate -",
                        "subsection Output\n set Directory = "
                        "/proc/elastosph_out\nend\n");
  EXPECT_EQ(proc.status, 1) << proc.output;
  // Root passes access() and meets the failed mkdir; others access().
  EXPECT_NE(proc.output.find(::geteuid() == 0 ? "'/proc' takes no new folder"
                                              : "'/proc' is not writable"),
            std::string::npos)
    << proc.output;
  const auto parent = std::filesystem::temp_directory_path() /
                      ("elastosph_cli_probe_" + std::to_string(::getpid()));
  std::filesystem::remove_all(parent);
  std::filesystem::create_directories(parent);
  const auto fresh =
    run("--validate -",
        "subsection Output\n set Directory = " + (parent / "a" / "b").string() +
          "\nend\n");
  EXPECT_EQ(fresh.status, 0) << fresh.output;
  EXPECT_TRUE(std::filesystem::is_empty(parent));
  std::filesystem::remove_all(parent);
}

TEST(CommandLine, SnapshotsAndWhatAnEarlierRunLeft)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_rerun_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string output =
    "subsection Output\n set Directory = " + dir.string() + "\n";
  // Snapshots keep their own interval when it is finer than the
  // receivers' (dt 0.125 at spacing 0.5: t = 0, 0.25, ..., 1).
  auto r =
    run("-",
        scene_with(output + " set Snapshot interval = 0.25\nend\n"
                            "subsection Receivers\n set Interval = 0.5\nend\n"
                            "subsection Time\n set End time = 1\nend\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream      pvd(dir / "sph" / "particles.pvd");
  std::ostringstream text;
  text << pvd.rdbuf();
  std::size_t n = 0;
  for (auto at = text.str().find("<DataSet"); at != std::string::npos;
       at      = text.str().find("<DataSet", at + 1))
    ++n;
  EXPECT_EQ(n, 5u) << text.str();
  ASSERT_TRUE(std::filesystem::exists(dir / "errors.csv"));
  // A second run into the same folder without an exact solution (a receiver
  // below the surface) and without snapshots keeps nothing of the first:
  // no errors.csv, no snapshot files.
  r = run("-",
          scene_with(output + "end\nsubsection Receivers\n set Points = 0, 0, "
                              "-1\nend\nsubsection Time\n set End time = "
                              "1\nend\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "errors.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "analytic"));
  EXPECT_FALSE(std::filesystem::exists(dir / "sph" / "particles_1.vtu"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sph" / "receivers.csv"));
  // A receiver whose window holds no exact signal (a point force's P wave
  // reaches (3, 0, 0) at 1.73, after End time) has an infinite relative
  // error: JSON says null, not inf.
  r = run("-",
          scene_with(output + "end\nsubsection Receivers\n set Points = 3, "
                              "0, 0\nend\nsubsection Surface load\n set Half "
                              "width = 0\nend\nsubsection Time\n set End "
                              "time = 1\nend\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream      json(dir / "summary.json");
  std::ostringstream summary;
  summary << json.rdbuf();
  EXPECT_NE(summary.str().find("\"rel_l2\": null"), std::string::npos)
    << summary.str();
  EXPECT_EQ(summary.str().find("inf"), std::string::npos) << summary.str();
  EXPECT_EQ(summary.str().find("nan"), std::string::npos) << summary.str();
  std::filesystem::remove_all(dir);
}

TEST(CommandLine, StabilityProtection)
{
  // The paper scheme's quintic spline is refused (above); Allow unstable
  // settings lets it through, and the paper scheme without the filter
  // validates with a warning naming the cause (doc/stability.md).
  const auto validate = [](const std::string &lines) {
    return run("--validate -", scene_with(lines));
  };
  auto r = validate("subsection SPH\n set Scheme = paper\n set Kernel = "
                    "quintic spline\n set Allow unstable settings = true\n"
                    "end\n");
  EXPECT_EQ(r.status, 0) << r.output;
  r = validate(
    "subsection SPH\n set Scheme = paper\n set Filter coefficient = 0\nend\n");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Warning: Scheme = paper with Filter coefficient = "
                          "0"),
            std::string::npos)
    << r.output;
  r = validate("subsection SPH\n set Scheme = paper\nend\n");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("Filter coefficient = 0"), std::string::npos)
    << r.output;
}

TEST(CommandLine, SmoothLoadIsNotTakenForABlowUp)
{
  // Energy checked at every step under the c6 bump (F ~ t^7), both
  // solvers: the energy at t_n that the checks use holds half of the next
  // step, which the work of the load up to t_n lacks; that work is zero at
  // step 1, where the stability checks used to stop this
  // healthy run.
  const auto out_dir = std::filesystem::temp_directory_path() /
                       ("elastosph_cli_smooth_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out_dir);
  const auto r =
    run("-",
        scene_with("set Methods = sph, fem\n"
                   "subsection Surface load\n set Time function = c6 bump\n"
                   "end\nsubsection Time\n set End time = 2\nend\n"
                   "subsection Output\n set Energy interval = 1\n"
                   " set Directory = " +
                   out_dir.string() + "\nend\n"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("unstable"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out_dir / "sph" / "energy.csv"));
  EXPECT_TRUE(std::filesystem::exists(out_dir / "fem" / "energy.csv"));
  std::filesystem::remove_all(out_dir);
}

TEST(CommandLine, SPHRunNeedsNoMPIRuntime)
{
  // An SPH-only scene, --help and --print-parameters do not start MPI: with
  // an environment where Open MPI's singleton start-up fails (no ssh/rsh on
  // the PATH for its daemon) they still run; before, every run aborted in
  // MPI_Init there.
  const auto out_dir = std::filesystem::temp_directory_path() /
                       ("elastosph_cli_nompi_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out_dir);
  const std::string no_mpi = "HOME=" + out_dir.string() + " PATH=/nonexistent";
  const auto        r      = elastosph_test::run_program(
    "-",
    scene_with("subsection Time\n set End time = 1\nend\nsubsection Output\n"
                           " set Directory = " +
               out_dir.string() + "\nend\n"),
    no_mpi);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out_dir / "sph" / "receivers.csv"))
    << r.output;
  EXPECT_NE(r.output.find("Errors (relative L2"), std::string::npos)
    << r.output;
  EXPECT_EQ(
    elastosph_test::run_program("--print-parameters", "", no_mpi).status,
    0);
  // The control: in that environment a FEM run, which needs MPI, cannot
  // start with Open MPI 4 (its singleton start-up needs a daemon), so the
  // SPH run above did without MPI. An MPI that starts without one (Open
  // MPI 5, MPICH) leaves nothing to show: said, not failed.
  const auto fem = elastosph_test::run_program(
    "-",
    scene_with("set Methods = fem\nsubsection FEM\n set Cell size = 1\nend\n"
               "subsection Time\n set End time = 0.5\nend\n"
               "subsection Output\n set Directory = " +
               (out_dir / "fem").string() + "\nend\n"),
    no_mpi);
  if (fem.status == 0)
    std::cout << "[note] this MPI starts without a daemon: the environment "
                 "does not block it, the control shows nothing\n";
  else
    EXPECT_NE(fem.output.find("MPI"), std::string::npos) << fem.output;
  std::filesystem::remove_all(out_dir);
}

TEST(CommandLine, UnknownOptionAndMissingFile)
{
  EXPECT_EQ(run("--frobnicate").status, 2);
  // --analyze checks its output folder before the analysis, not after.
  const auto analyze =
    run("--analyze -",
        scene_with("subsection Output\n set Directory = " +
                   std::string(ELASTOSPH_SOURCE_DIR) + "/README.md\nend\n"));
  EXPECT_EQ(analyze.status, 1) << analyze.output;
  EXPECT_NE(analyze.output.find("entry 'Directory'"), std::string::npos)
    << analyze.output;
  // ... and the scene as a run would, before any symbol is computed: a 2D
  // box of 8 spacings is too small for the order-6 closures (the analyser
  // found it after the lattice symbols, in a message without its entry,
  // and left an empty analysis folder).
  const auto small_dir = std::filesystem::temp_directory_path() /
                         ("elastosph_cli_small_" + std::to_string(::getpid()));
  std::filesystem::remove_all(small_dir);
  const auto small =
    run("--analyze -",
        "set Dimension = 2\nsubsection Geometry\n set Lower corner = -2, -4\n"
        " set Upper corner = 2, 0\nend\nsubsection Surface load\n"
        " set Center = 0, 0\nend\nsubsection Receivers\n set Points = 0, 0\n"
        "end\nsubsection Output\n set Directory = " +
          small_dir.string() + "\nend\n");
  EXPECT_EQ(small.status, 1) << small.output;
  EXPECT_NE(small.output.find("entry 'Particle spacing'"), std::string::npos)
    << small.output;
  EXPECT_EQ(small.output.find("lattice symbol"), std::string::npos)
    << small.output;
  EXPECT_FALSE(std::filesystem::exists(small_dir));
  // What the stability guard refuses in a run (h / s = 1.5) is what the
  // analyser is there to analyse.
  const auto wide =
    run("--analyze -",
        "set Dimension = 2\nsubsection SPH\n set Scheme = paper\n"
        " set Smoothing length = 0.75\nend\nsubsection Output\n"
        " set Directory = " +
          small_dir.string() + "\nend\n");
  EXPECT_EQ(wide.status, 0) << wide.output;
  EXPECT_TRUE(
    std::filesystem::exists(small_dir / "analysis" / "stability.csv"));
  std::filesystem::remove_all(small_dir);
  // A FEM-only scene: its FEM's symbol alone, at its node spacing (Q2 on
  // cells of 0.5), whose dt_max bounds the box's (the lattice has no free
  // face): measured 0.0896 against the box's 0.0885.
  const std::string fem_scene =
    "set Methods = fem\nsubsection FEM\n set Cell size = 0.5\nend\n"
    "subsection Output\n set Directory = " +
    small_dir.string() + "\nend\n";
  // An earlier SPH analysis's box runs there are not this one's.
  std::filesystem::create_directories(small_dir / "analysis");
  std::ofstream(small_dir / "analysis" / "box_runs.csv") << "stale\n";
  const auto fem = run("--analyze -", fem_scene);
  EXPECT_EQ(fem.status, 0) << fem.output;
  EXPECT_NE(fem.output.find("the FEM's lattice symbol only (Q2, node spacing "
                            "0.25"),
            std::string::npos)
    << fem.output;
  {
    std::ifstream csv(small_dir / "analysis" / "stability.csv");
    std::string   header, row, rest;
    std::getline(csv, header);
    std::getline(csv, row);
    EXPECT_FALSE(std::getline(csv, rest)) << rest;
    ASSERT_EQ(row.rfind("fem_q2,", 0), 0u) << row;
    const double dt_max = std::stod(elastosph::split_list(row, ',').at(2));
    const auto   bound  = run("--validate -", fem_scene);
    const auto   at     = bound.output.find("(bound ");
    ASSERT_NE(at, std::string::npos) << bound.output;
    const double box = std::stod(bound.output.substr(at + 7));
    EXPECT_GT(dt_max, box);
    EXPECT_LT(dt_max, 1.05 * box);
    EXPECT_FALSE(
      std::filesystem::exists(small_dir / "analysis" / "box_runs.csv"));
  }
  std::filesystem::remove_all(small_dir);
  const auto q3 = run("--analyze -",
                      fem_scene + "subsection FEM\n set Polynomial degree = 3\n"
                                  "end\n");
  EXPECT_EQ(q3.status, 1) << q3.output;
  EXPECT_NE(q3.output.find("entry 'Polynomial degree'"), std::string::npos)
    << q3.output;
  EXPECT_FALSE(std::filesystem::exists(small_dir / "analysis"));
  const auto both = run("--validate --analyze -");
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.output.find("exclude each other"), std::string::npos)
    << both.output;
  const auto version = run("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.output.rfind("ElastoSPH ", 0), 0u) << version.output;
  EXPECT_NE(version.output.find("deal.II 9."), std::string::npos)
    << version.output;
  const auto r = run("/nonexistent/scene.prm");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("/nonexistent/scene.prm"), std::string::npos);
  // An ifstream opens a directory and reads nothing: it ran the default
  // scene before.
  const auto d = run("--validate " + std::string(ELASTOSPH_SOURCE_DIR));
  EXPECT_EQ(d.status, 1);
  EXPECT_NE(d.output.find("is a directory"), std::string::npos) << d.output;
}

TEST(CommandLine, BenchmarkParameterReferenceIsCurrent)
{
  // doc/benchmark_parameters.prm: the sweep files' section, regenerate with
  //   build/elastosph --print-benchmark-parameters >
  //   doc/benchmark_parameters.prm
  const auto         r = run("--print-benchmark-parameters");
  std::ifstream      in(std::string(ELASTOSPH_SOURCE_DIR) +
                   "/doc/benchmark_parameters.prm");
  std::ostringstream doc;
  doc << in.rdbuf();
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("subsection Benchmark"), std::string::npos);
  EXPECT_NE(r.output.find("set Receivers"), std::string::npos);
  EXPECT_EQ(r.output, doc.str()) << "doc/benchmark_parameters.prm is stale: "
                                    "regenerate it with "
                                    "--print-benchmark-parameters";
}

TEST(CommandLine, ParameterReferenceIsCurrent)
{
  // doc/parameters.prm is generated by --print-parameters; regenerate with
  //   build/elastosph --print-parameters > doc/parameters.prm
  const auto    r = run("--print-parameters");
  std::ifstream in(std::string(ELASTOSPH_SOURCE_DIR) + "/doc/parameters.prm");
  std::ostringstream doc;
  doc << in.rdbuf();
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output, doc.str())
    << "doc/parameters.prm is stale: regenerate it with --print-parameters";
  // Every entry carries documentation: a comment line right above it.
  std::istringstream lines(r.output);
  std::string        line, previous;
  unsigned int       n_entries = 0;
  while (std::getline(lines, line))
    {
      const auto first = line.find_first_not_of(' ');
      if (first != std::string::npos && line.compare(first, 4, "set ") == 0)
        {
          ++n_entries;
          const auto p = previous.find_first_not_of(' ');
          EXPECT_TRUE(p != std::string::npos && previous[p] == '#')
            << "undocumented: " << line;
        }
      previous = line;
    }
  EXPECT_GT(n_entries, 40u);
}

TEST(CommandLine, TwoDimensionalScenesTakeTwoDimensionalDefaults)
{
  // 'set Dimension = 2' alone is the 2D form of the default scene: the
  // entries left at their 3D defaults (corners, load centre and face,
  // receivers, the expressions) take their 2D ones.
  const auto minimal = run("--validate -", "set Dimension = 2\n");
  EXPECT_EQ(minimal.status, 0) << minimal.output;
  // On a mesh the load centre stays the 3D default: the message says so
  // and what to set.
  const auto mesh_centre =
    run("--validate -",
        "set Dimension = 2\nsubsection Geometry\n set Shape = gmsh\n"
        " set Mesh file = " +
          std::string(ELASTOSPH_SOURCE_DIR) + "/tests/data/l_shape.msh\nend\n");
  EXPECT_EQ(mesh_centre.status, 1) << mesh_centre.output;
  EXPECT_NE(mesh_centre.output.find("That is the 3D default (the Lamb load's "
                                    "centre), which only the default box "
                                    "replaces in 2D"),
            std::string::npos)
    << mesh_centre.output;
  for (const std::string w :
       {"Scene is valid", "(-3.5, -7) to (3.5, 0)", "boundary id 3"})
    EXPECT_NE(minimal.output.find(w), std::string::npos) << minimal.output;
  // A fixed face and a traction with the default expressions.
  const auto fixed =
    run("--validate -",
        "set Dimension = 2\nsubsection Boundary conditions\n set Fixed = 2\n"
        "end\nsubsection Traction\n set Boundary ids = 0\nend\n");
  EXPECT_EQ(fixed.status, 0) << fixed.output;
  // On a mesh the ids are its tags: the load stays on the default id 5
  // (tests/data/l_shape.msh: x = 0), not the box's top id 3.
  const auto mesh =
    run("--validate -",
        "set Dimension = 2\nsubsection Geometry\n set Shape = gmsh\n"
        " set Mesh file = " +
          std::string(ELASTOSPH_SOURCE_DIR) +
          "/tests/data/l_shape.msh\nend\nsubsection SPH\n"
          " set Scheme = weak form\n set Particle spacing = 0.125\nend\n"
          "subsection Surface load\n set Center = 0, 1\nend\n"
          "subsection Receivers\n set Points = 0, 1.5\nend\n");
  EXPECT_EQ(mesh.status, 0) << mesh.output;
  EXPECT_NE(mesh.output.find("boundary id 5: 17 particles, free, loaded"),
            std::string::npos)
    << mesh.output;
  // What a scene sets itself is kept: a 3-component centre in 2D fails.
  const auto bad = run("--validate -",
                       "set Dimension = 2\nsubsection Surface load\n"
                       " set Center = 0, 0, 0\nend\n");
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("'Center'"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("3 components"), std::string::npos) << bad.output;
}

TEST(CommandLine, ParameterDumpIsAValidScene)
{
  // --print-parameters writes every entry at its default, the paper's
  // ablation switches included: as a scene (the default scheme) it must
  // validate; a non-default switch is still refused (BadInputFailsWithout
  // Output).
  const auto dump = run("--print-parameters");
  ASSERT_EQ(dump.status, 0);
  const auto r = run("--validate -", dump.output);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Scene is valid"), std::string::npos) << r.output;
}

// SPH against FEM when the FEM samples its receivers unevenly (Interval
// 0.13 is no multiple of its step): the comparison runs on the uniform
// grid of the interval (it stopped in the time shift before, after both
// runs), and its error is bounded through the exact solution:
// |s - f| <= |s - a| + |f - a| and |f| >= (1 - e_f) |a| give
// e_sf <= (e_s + e_f) / (1 - e_f).
TEST(CommandLine, SPHAgainstFEMOnUnevenSamples)
{
  const auto out_dir = std::filesystem::temp_directory_path() /
                       ("elastosph_cli_svf_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out_dir);
  const auto r = run(
    "-",
    "set Dimension = 2\nset Methods = sph, fem\n"
    "subsection Geometry\n set Lower corner = -2, -2\n"
    " set Upper corner = 2, 0\nend\n"
    "subsection SPH\n set Scheme = weak form\n set Particle spacing = 0.25\n"
    " set Smoothing length = 0.25\nend\n"
    "subsection FEM\n set Cell size = 0.5\nend\n"
    "subsection Boundary conditions\n set Free = 3\n"
    " set Transmitting = 0, 1, 2\nend\n"
    "subsection Surface load\n set Boundary id = 3\n set Center = 0, 0\n"
    " set Half width = 0.5\n set Time function = triangle\n"
    " set Pulse duration = 1\nend\n"
    "subsection Time\n set End time = 2\nend\n"
    // One window for all three rows (SPH against FEM: the whole run).
    "subsection Receivers\n set Points = 0, 0; 1, 0\n set Interval = 0.13\n"
    " set Error window end = 2\nend\n"
    "subsection Output\n set Directory = " +
      out_dir.string() + "\n set Plot = false\nend\n");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream                 csv(out_dir / "errors.csv");
  std::string                   line;
  std::map<std::string, double> e;
  std::getline(csv, line);
  while (std::getline(csv, line))
    {
      std::stringstream s(line);
      std::string       method, receiver, component, l2;
      std::getline(s, method, ',');
      std::getline(s, receiver, ',');
      std::getline(s, component, ',');
      std::getline(s, l2, ',');
      e[method + receiver + component] = std::stod(l2);
    }
  for (const std::string key : {"0uy", "0vy", "1uy", "1vy"})
    {
      ASSERT_TRUE(e.count("sph_vs_fem" + key)) << key;
      const double es = e.at("sph" + key), ef = e.at("fem" + key),
                   esf = e.at("sph_vs_fem" + key);
      std::cout << "receiver " << key << ": SPH " << es << ", FEM " << ef
                << ", SPH vs FEM " << esf << "\n";
      EXPECT_GT(esf, 0.);
      // The 1 % covers the resampling of each trace.
      EXPECT_LE(esf, 1.01 * (es + ef) / (1 - ef)) << key;
    }
  std::filesystem::remove_all(out_dir);
}

// A run that fails after it started writing (here: unstable, a step three
// times the bound forced) takes its results with it: no snapshots, traces
// or summary stay, the user's own files in the folder do, and so do the
// results of an earlier run there, as they were.
TEST(CommandLine, FailedRunLeavesNoHalfResult)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_failed_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "mine\n";
  // Leapfrog at three times its bound: unstable within the run.
  const std::string unstable =
    "subsection Time\n set Integrator = leapfrog\n set Time step = 0.5\n"
    " set Force time step = true\n set End time = 30\nend\n";
  const auto r =
    run("-",
        scene_with(unstable + "subsection Output\n set Directory = " +
                   dir.string() + "\n set Snapshot interval = 1\nend\n"));
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("unstable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("incomplete results are removed"), std::string::npos)
    << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "notes.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "sph")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));

  const auto read = [](const std::filesystem::path &f) {
    std::ifstream     in(f);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const std::string quick = "subsection Time\n set End time = 0.5\nend\n"
                            "subsection Output\n set Directory = " +
                            dir.string() + "\n set Plot = false\nend\n";
  ASSERT_EQ(run("-", scene_with(quick)).status, 0);
  EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));
  const std::string traces  = read(dir / "sph" / "receivers.csv");
  const std::string summary = read(dir / "summary.json");
  ASSERT_FALSE(traces.empty());
  const auto failed = run("-", scene_with(quick + unstable));
  EXPECT_EQ(failed.status, 3) << failed.output;
  EXPECT_NE(failed.output.find("the earlier results there are back"),
            std::string::npos)
    << failed.output;
  EXPECT_EQ(read(dir / "sph" / "receivers.csv"), traces);
  EXPECT_EQ(read(dir / "summary.json"), summary);
  EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));
  // A run killed while it wrote leaves its partial results and the earlier
  // ones moved aside; the next run puts those back before it starts (here
  // one that fails, so that they stay).
  std::filesystem::create_directories(dir / ".elastosph_previous" / "sph");
  std::filesystem::rename(dir / "sph" / "receivers.csv",
                          dir / ".elastosph_previous" / "sph" /
                            "receivers.csv");
  std::ofstream(dir / ".elastosph_previous" / "replaced")
    << "moved sph\nnew errors.csv\n";
  std::ofstream(dir / "sph" / "receivers.csv") << "partial\n";
  const auto after_kill = run("-", scene_with(quick + unstable));
  EXPECT_EQ(after_kill.status, 3) << after_kill.output;
  EXPECT_NE(after_kill.output.find("that an interrupted run had moved aside"),
            std::string::npos)
    << after_kill.output;
  EXPECT_EQ(read(dir / "sph" / "receivers.csv"), traces);
  // Listed as the killed run's own ("new"): removed.
  EXPECT_FALSE(std::filesystem::exists(dir / "errors.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));
  // A clearing after a successful run, cut off before the folder went (its
  // list gone first): nothing of it is taken for results, and a successful
  // run then leaves its own results and no folder.
  std::filesystem::create_directories(dir / ".elastosph_previous" / "sph");
  std::ofstream(dir / ".elastosph_previous" / "sph" / "receivers.csv")
    << "stale\n";
  ASSERT_EQ(run("-", scene_with(quick)).status, 0);
  EXPECT_EQ(read(dir / "sph" / "receivers.csv"), traces);
  EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));
  std::filesystem::remove(dir / "summary.json");
  std::filesystem::remove_all(dir / "sph");
  // An empty folder the user made stays; one the run made goes.
  for (const bool made_by_user : {true, false})
    {
      std::filesystem::remove_all(dir);
      if (made_by_user)
        std::filesystem::create_directories(dir);
      const auto again =
        run("-",
            scene_with(unstable + "subsection Output\n set Directory = " +
                       dir.string() + "\nend\n"));
      EXPECT_EQ(again.status, 3) << again.output;
      EXPECT_EQ(std::filesystem::exists(dir), made_by_user);
    }
  std::filesystem::remove_all(dir);
}

// SIGTERM or Ctrl-C during the time loop stops the run at its next step as
// a failure does (what it wrote removed, the earlier results back) and it
// exits with 128 + the signal's number.
// The FEM snapshots hold the solution: at a mesh vertex the last VTU
// (t = End time; each cell's copy of the vertex) has the displacement and
// velocity of the FEM receiver there, in single precision (Float32), read
// back with an independent decoder (vtu_test_tools.h).
TEST(CommandLine, FEMSnapshotsHoldTheReceiverValues)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_fem_vtu_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto r = run("-",
                     "set Dimension = 2\nset Methods = fem\n"
                     "subsection Geometry\n set Lower corner = -2, -3\n"
                     " set Upper corner = 2, 0\nend\n"
                     "subsection FEM\n set Polynomial degree = 2\n"
                     " set Cell size = 0.5\nend\n"
                     "subsection Surface load\n set Center = 0, 0\nend\n"
                     "subsection Time\n set End time = 1\nend\n"
                     "subsection Receivers\n set Points = 1, 0; 0.5, -1\n"
                     " set Interval = 0.25\nend\n"
                     "subsection Output\n set Directory = " +
                       dir.string() +
                       "\n set Plot = false\n set Snapshot interval = 0.25\n"
                       "end\n");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto series =
    elastosph::ReceiverSeries<2>::read_csv((dir / "fem" / "receivers.csv"));
  ASSERT_GE(series.n_times(), 2u);
  const unsigned int last = series.n_times() - 1;
  ASSERT_NEAR(series.times()[last], 1.0, 1e-12);
  const auto vtu =
    elastosph_test::read_vtu((dir / "fem" / "solution_0004.0.vtu").string());
  ASSERT_EQ(vtu.point_data.count("displacement"), 1u);
  ASSERT_EQ(vtu.point_data.count("velocity"), 1u);
  const auto &u       = vtu.point_data.at("displacement").values;
  const auto &v       = vtu.point_data.at("velocity").values;
  double      largest = 0;
  for (unsigned int k = 0; k < 2; ++k)
    for (unsigned int d = 0; d < 2; ++d)
      largest = std::max(largest, std::abs(series.velocity(k, last)[d]));
  std::cout << "[measured] FEM receiver velocities at t = 1: "
            << series.velocity(0, last) << "; " << series.velocity(1, last)
            << ", displacements " << series.displacement(0, last) << "; "
            << series.displacement(1, last) << "\n";
  ASSERT_GT(largest, 0.01);
  for (unsigned int k = 0; k < 2; ++k)
    {
      unsigned int copies = 0;
      for (unsigned int p = 0; p < vtu.n_points; ++p)
        if (std::abs(vtu.points.values[3 * p] - series.positions()[k][0]) <
              1e-6 &&
            std::abs(vtu.points.values[3 * p + 1] - series.positions()[k][1]) <
              1e-6)
          {
            ++copies;
            for (unsigned int d = 0; d < 2; ++d)
              {
                EXPECT_NEAR(u[3 * p + d],
                            series.displacement(k, last)[d],
                            1e-6 * series.displacement(k, last).norm())
                  << "receiver " << k;
                EXPECT_NEAR(v[3 * p + d],
                            series.velocity(k, last)[d],
                            1e-6 * largest)
                  << "receiver " << k;
              }
          }
      // (1, 0) on the top face: two cells; (0.5, -1) inside: four.
      EXPECT_EQ(copies, k == 0 ? 2u : 4u) << "receiver " << k;
    }
  std::filesystem::remove_all(dir);
}

// A reference that is round-off over the window (FEM ahead of the first
// arrival: 1e-22) gives an undefined relative error, not 4e15: shaken from
// its bottom face, the 2D box's top has not moved by t = 1.
TEST(CommandLine, NegligibleReferenceGivesNoNumber)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_negligible_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto r =
    run("-",
        "set Dimension = 2\nset Methods = sph, fem\n"
        "subsection Surface load\n set Boundary id = -1\nend\n"
        "subsection Boundary conditions\n set Fixed = 2\n"
        " set Fixed displacement = 0.01*sin(pi*t)*(1+x/7); 0.02*t*t\n"
        " set Transmitting = 0, 1\nend\n"
        "subsection Receivers\n set Points = 0, -7; 0, 0\n set Interval = 0\n"
        "end\nsubsection Time\n set End time = 1\n set Time step = 0.025\nend\n"
        "subsection Output\n set Directory = " +
          dir.string() + "\n set Plot = false\nend\n");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const std::string c : {"ux", "uy", "vx", "vy"})
    EXPECT_NE(r.output.find("sph_vs_fem receiver 1 " + c +
                            ": undefined (the reference is zero or below "
                            "1e-6 of its largest value in the run"),
              std::string::npos)
      << c << "\n"
      << r.output;
  // The shaken face itself has a number.
  EXPECT_NE(r.output.find("sph_vs_fem receiver 0 uy: "), std::string::npos);
  EXPECT_EQ(r.output.find("sph_vs_fem receiver 0 uy: undefined"),
            std::string::npos)
    << r.output;
  std::filesystem::remove_all(dir);
}

// The Gmsh box of tests/data (2 x 1 x 1, edges of 1) as a scene's
// geometry.
const std::string small_box_mesh =
  "subsection Geometry\n set Shape = gmsh\n"
  " set Mesh file = " ELASTOSPH_TEST_DATA "/small_box.msh\nend\n";

// A Gmsh mesh is refined until no edge exceeds the FEM Cell size: the
// set-up report says what the FEM got (it said nothing; small_box.msh's
// edges of 1 halve to 0.125 for 0.2), with its points per wavelength.
TEST(CommandLine, FEMCellSizeOnAMeshIsReported)
{
  const auto r =
    run("--validate -",
        "set Methods = fem\n" + small_box_mesh +
          "subsection FEM\n set Cell size = 0.2\nend\n"
          "subsection Boundary conditions\n set Free = 2\n set Transmitting ="
          "\nend\n"
          "subsection Surface load\n set Boundary id = 2\n"
          " set Center = 1, 0.5, 1\n set Half width = 0.25\nend\n"
          "subsection Receivers\n set Points = 1, 0.5, 1\nend\n");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Cell size 0.2 gives cells of 0.125 on this mesh "
                          "(its refined longest edge): 29 node spacings per "
                          "Rayleigh wavelength (FEM Q2)"),
            std::string::npos)
    << r.output;
}

// The consistent scheme's singular moment matrix (a coarse mesh lattice)
// names the entry that cures it, as every other refusal does.
TEST(CommandLine, SingularMomentMatrixNamesTheEntry)
{
  const auto r =
    run("--validate -",
        small_box_mesh +
          "subsection SPH\n set Scheme = consistent\n"
          " set Particle spacing = 1.5\nend\n"
          "subsection Boundary conditions\n set Transmitting =\nend\n"
          "subsection Surface load\n set Boundary id = -1\nend\n"
          "subsection Receivers\n set Points =\nend\n");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("entry 'Smoothing length' in subsection 'SPH': "
                          "Scheme = consistent: the moment matrix of "
                          "particle"),
            std::string::npos)
    << r.output;
}

// A run replaces its method folders whole: one that holds a file a run
// does not write (Directory = . next to a user's own 'sph' folder) is
// refused before anything moves, and the file stays; an earlier run's
// folder is replaced as before.
TEST(CommandLine, ForeignFilesInAMethodFolderAreKept)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_foreign_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string scene =
    scene_with("subsection Output\n set Directory = " + dir.string() +
               "\n set Plot = false\nend\n"
               "subsection Time\n set End time = 0.2\nend\n");
  ASSERT_EQ(run("-", scene).status, 0);
  ASSERT_EQ(run("-", scene).status, 0) << "a rerun replaces its own results";
  std::ofstream(dir / "sph" / "mydata.txt") << "keep me\n";
  const auto refused = run("-", scene);
  EXPECT_NE(refused.status, 0);
  EXPECT_NE(refused.output.find("entry 'Directory' in subsection 'Output'"),
            std::string::npos)
    << refused.output;
  EXPECT_NE(refused.output.find("holds 'mydata.txt', which a run does not "
                                "write"),
            std::string::npos)
    << refused.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "sph" / "mydata.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "sph" / "receivers.csv"));
  std::filesystem::remove_all(dir);
}

TEST(CommandLine, StopSignalRestoresEarlierResults)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_signal_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto read = [](const std::filesystem::path &f) {
    std::ifstream     in(f);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const std::string output =
    "subsection Output\n set Directory = " + dir.string() +
    "\n set Plot = false\nend\n";
  ASSERT_EQ(
    run("-", scene_with(output + "subsection Time\n set End time = 0.5\nend\n"))
      .status,
    0);
  const std::string traces  = read(dir / "sph" / "receivers.csv");
  const std::string summary = read(dir / "summary.json");
  ASSERT_FALSE(traces.empty());
  // Millions of steps: the run is still in its time loop when stopped.
  const auto scene_file = dir.string() + ".prm";
  std::ofstream(scene_file)
    << scene_with(output + "subsection Time\n set End time = 1e6\nend\n");
  const auto log_file = dir.string() + ".log";
  for (const int stop : {SIGTERM, SIGINT})
    {
      std::filesystem::remove(log_file);
      const pid_t child = fork();
      ASSERT_GE(child, 0);
      if (child == 0)
        {
          // As from a terminal: a background job's children start with
          // SIGINT ignored, which the program leaves so.
          std::signal(SIGINT, SIG_DFL);
          const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT, 0644);
          ::dup2(fd, 1);
          ::dup2(fd, 2);
          ::execl(ELASTOSPH_BINARY,
                  ELASTOSPH_BINARY,
                  scene_file.c_str(),
                  static_cast<char *>(nullptr));
          ::_exit(127);
        }
      // The first progress line comes after 2 s in the time loop.
      bool stepping = false;
      for (int k = 0; k < 1200 && !stepping; ++k)
        {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          stepping = read(log_file).find("  SPH step ") != std::string::npos;
        }
      EXPECT_TRUE(stepping) << read(log_file);
      ::kill(child, stop);
      int status = 0;
      ASSERT_EQ(::waitpid(child, &status, 0), child);
      const std::string log = read(log_file);
      ASSERT_TRUE(WIFEXITED(status)) << log;
      EXPECT_EQ(WEXITSTATUS(status), 128 + stop) << log;
      EXPECT_NE(log.find("stopped by signal " + std::to_string(stop) + " (" +
                         strsignal(stop) + ") at SPH step"),
                std::string::npos)
        << log;
      EXPECT_NE(log.find("The run stopped: its incomplete results are "
                         "removed"),
                std::string::npos)
        << log;
      EXPECT_NE(log.find("the earlier results there are back"),
                std::string::npos)
        << log;
      EXPECT_EQ(read(dir / "sph" / "receivers.csv"), traces);
      EXPECT_EQ(read(dir / "summary.json"), summary);
      EXPECT_FALSE(std::filesystem::exists(dir / ".elastosph_previous"));
    }
  std::filesystem::remove_all(dir);
  std::filesystem::remove(scene_file);
  std::filesystem::remove(log_file);
}

// A traction defined from t = 0 on only (sqrt(t)): the fourth-order step's
// F_tt at t = 0 reads it at t = -dt, where it continues linearly as the
// fixed displacement does (it stopped as "not finite at t = -0.125").
TEST(CommandLine, TractionDefinedFromTimeZeroOnly)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_sqrt_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto r = run("-",
                     scene_with("subsection Traction\n set Boundary ids = 5\n"
                                " set Expression = 0; 0; -0.1*sqrt(t)\nend\n"
                                "subsection Surface load\n set Boundary id = "
                                "-1\nend\n"
                                "subsection Time\n set End time = 1\nend\n"
                                "subsection Output\n set Directory = " +
                                dir.string() + "\n set Plot = false\nend\n"));
  EXPECT_EQ(r.status, 0) << r.output;
  // Evaluated at t >= 0 only (sqrt(t) is NaN before): every value is
  // finite, and the pull -0.1 sqrt(t) on the whole top face has moved its
  // centre down by the end.
  const auto series = elastosph::ReceiverSeries<3>::read_csv(
    (dir / "sph" / "receivers.csv").string());
  ASSERT_GT(series.n_times(), 2u);
  for (unsigned int rec = 0; rec < series.n_receivers(); ++rec)
    for (unsigned int k = 0; k < series.n_times(); ++k)
      for (unsigned int d = 0; d < 3; ++d)
        {
          ASSERT_TRUE(std::isfinite(series.displacement(rec, k)[d]));
          ASSERT_TRUE(std::isfinite(series.velocity(rec, k)[d]));
        }
  EXPECT_LT(series.displacement(0, series.n_times() - 1)[2], -1e-3);
  std::filesystem::remove_all(dir);
}

// SPH and FEM on a 2D Gmsh mesh with a surface load: the run compares the
// two (sph_vs_fem) over the whole run, since a mesh has no box faces to
// time a reflection from (it stopped after both runs, reading the 3D
// default box corners, and removed every result).
TEST(CommandLine, SPHAgainstFEMOnAGmshMesh)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_gmsh_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string scene =
    "set Dimension = 2\nset Methods = sph, fem\n"
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
    std::string(ELASTOSPH_SOURCE_DIR) +
    "/tests/data/l_shape.msh\nend\n"
    "subsection SPH\n set Scheme = weak form\n set Particle spacing = 0.125\n"
    "end\nsubsection FEM\n set Cell size = 0.5\nend\n"
    "subsection Boundary conditions\n set Fixed = 1\n"
    " set Fixed displacement = 0; 0\n set Free = 3, 4\n"
    " set Transmitting = 2, 5\nend\n"
    "subsection Surface load\n set Boundary id = 4\n set Center = 0.5, 2\n"
    " set Half width = 0.25\n set Time function = ricker\n"
    " set Pulse duration = 1\nend\n"
    "subsection Time\n set End time = 2\nend\n"
    "subsection Receivers\n set Points = 0.5, 0.5\n set Interval = 0.05\nend\n"
    "subsection Output\n set Directory = " +
    dir.string() + "\n set Plot = false\nend\n";
  const auto r = run("-", scene);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "errors.csv");
  std::string   line;
  unsigned int  rows = 0;
  while (std::getline(in, line))
    if (line.rfind("sph_vs_fem,", 0) == 0)
      {
        ++rows;
        // window_end is the last column: the whole run.
        EXPECT_EQ(line.substr(line.rfind(',') + 1), "2") << line;
      }
  EXPECT_EQ(rows, 4u); // u and v, x and y, at the one receiver
  std::filesystem::remove_all(dir);
}

// On a mesh the particles are the refined mesh's vertices, up to half the
// Particle spacing apart (l_shape.msh has edges of 1: 0.1 is met at 1/16 =
// 0.0625): the default smoothing length and the stability guard use their
// spacing (h 0.1 = 1.6 of it passed the guard as 1.0 before). A square load
// on a face of another id is refused, as the FEM refuses it (the SPH ran
// without load).
TEST(CommandLine, GmshMeshSpacingAndLoad)
{
  const std::string scene =
    "set Dimension = 2\nset Methods = sph\n"
    "subsection Geometry\n set Shape = gmsh\n set Mesh file = " +
    std::string(ELASTOSPH_SOURCE_DIR) +
    "/tests/data/l_shape.msh\nend\n"
    "subsection SPH\n set Scheme = consistent\n set Particle spacing = 0.1\n"
    "end\nsubsection Boundary conditions\n set Fixed = 1\n"
    " set Fixed displacement = 0; 0\n set Free = 3, 4\n"
    " set Transmitting = 2, 5\nend\n"
    "subsection Surface load\n set Boundary id = 4\n set Center = 0.5, 2\n"
    " set Half width = 0.25\nend\n"
    "subsection Receivers\n set Points = 0.5, 0.5\nend\n";
  const auto valid = run("--validate -", scene);
  ASSERT_EQ(valid.status, 0) << valid.output;
  EXPECT_NE(valid.output.find("gives particles 0.0625 apart"),
            std::string::npos)
    << valid.output;
  EXPECT_NE(valid.output.find("spacing 0.0625, h 0.0625"), std::string::npos)
    << valid.output;
  const auto wide =
    run("--validate -",
        scene + "subsection SPH\n set Smoothing length = 0.1\nend\n");
  EXPECT_EQ(wide.status, 1) << wide.output;
  EXPECT_NE(wide.output.find("1.6 particle spacings"), std::string::npos)
    << wide.output;
  // (1.5, 1) is on id 3.
  const auto off =
    run("--validate -",
        scene + "subsection Surface load\n set Center = 1.5, 1\nend\n");
  EXPECT_EQ(off.status, 1) << off.output;
  EXPECT_NE(off.output.find("'Center'"), std::string::npos) << off.output;
  EXPECT_NE(off.output.find("(1.5, 1) with Half width 0.25 covers no particle "
                            "patch of the loaded Boundary id 4"),
            std::string::npos)
    << off.output;
  // (0.5, 1.5) lies 0.5 below id 4 (y = 2): the square does not reach it
  // (its y was ignored: the face under it was loaded), as the FEM says.
  for (const std::string methods : {"sph", "fem"})
    {
      const auto below =
        run("--validate -",
            scene + "set Methods = " + methods +
              "\nsubsection Surface load\n set Center = 0.5, 1.5\nend\n");
      EXPECT_EQ(below.status, 1) << methods << below.output;
      EXPECT_NE(below.output.find("(0.5, 1.5) with Half width 0.25 covers no"),
                std::string::npos)
        << methods << below.output;
    }
  // 0.2 below it the square still reaches the face.
  EXPECT_EQ(run("--validate -",
                scene +
                  "subsection Surface load\n set Center = 0.5, 1.8\nend\n")
              .status,
            0);
}

// Expressions know the constant pi; one that depends on t with the
// automatic time step gets a warning (the step follows the stability
// bound and a Surface load's pulse only), a given Time step none.
TEST(CommandLine, ExpressionsKnowPiAndTheStepWarns)
{
  const std::string box =
    "set Dimension = 2\n"
    "subsection Geometry\n set Lower corner = 0, 0\n set Upper corner = 10, 8\n"
    "end\nsubsection SPH\n set Particle spacing = 0.5\nend\n"
    "subsection Boundary conditions\n set Fixed = 2\n set Free = 3\n"
    " set Transmitting = 0, 1\n set Fixed displacement = 0; 0\nend\n"
    "subsection Surface load\n set Boundary id = -1\n set Center = 0, 0\nend\n"
    "subsection Receivers\n set Points = 5, 8\nend\n"
    "subsection Traction\n set Boundary ids = 3\n"
    " set Expression = 0; -(t < 1 ? sin(pi * t)^2 : 0)\nend\n";
  const auto automatic = run("--validate -", box);
  EXPECT_EQ(automatic.status, 0) << automatic.output;
  EXPECT_NE(automatic.output.find("Warning: Traction/Expression"),
            std::string::npos)
    << automatic.output;
  const auto given =
    run("--validate -", box + "subsection Time\n set Time step = 0.05\nend\n");
  EXPECT_EQ(given.status, 0) << given.output;
  EXPECT_EQ(given.output.find("Warning"), std::string::npos) << given.output;
  // A constant traction (no t) gets no warning either; 'tan(x)' is not t.
  const auto steady =
    run("--validate -",
        box + "subsection Traction\n"
              " set Expression = 0; -0.1 * tan(x / 20)\nend\n");
  EXPECT_EQ(steady.status, 0) << steady.output;
  EXPECT_EQ(steady.output.find("Warning"), std::string::npos) << steady.output;
  // A load square reaching past its face: said (only its part on the face
  // is loaded).
  const auto wide =
    run("--validate -",
        "subsection Surface load\n set Center = 3, 0, 0\n"
        "end\nsubsection Receivers\n set Points = 1, 0, 0\nend\n"
        "subsection Surface load\n set Half width = 1\nend\n");
  EXPECT_EQ(wide.status, 0) << wide.output;
  EXPECT_NE(wide.output.find("Warning: Surface load/Half width 1 reaches past "
                             "the face in x (Center 3, the face -3.5 to 3.5): "
                             "only the part on the face is loaded."),
            std::string::npos)
    << wide.output;
  // A receiver Interval above Pulse duration / 16 undersamples the pulse
  // that the errors are measured on: said; T / 16 itself is not.
  for (const double interval : {0.3, 0.125})
    {
      const auto coarse = run("--validate -",
                              "subsection Receivers\n set Interval = " +
                                elastosph::format_number(interval) + "\nend\n");
      EXPECT_EQ(coarse.status, 0) << coarse.output;
      EXPECT_EQ(coarse.output.find(
                  "Warning: Receivers/Interval 0.3 samples the load's pulse "
                  "(Pulse duration 2) fewer than 16 times") !=
                  std::string::npos,
                interval == 0.3)
        << coarse.output;
    }
  // Expressions set for no boundary id act nowhere: said.
  const auto nowhere =
    run("--validate -",
        box + "subsection Time\n set Time step = 0.05\nend\n"
              "subsection Boundary conditions\n set Fixed =\n"
              " set Free = 2, 3\nend\n"
              "subsection Traction\n set Boundary ids =\nend\n");
  EXPECT_EQ(nowhere.status, 0) << nowhere.output;
  for (const std::string entry :
       {"Boundary conditions/Fixed displacement is set, but no boundary id is "
        "Fixed: it acts nowhere",
        "Traction/Expression is set, but Traction/Boundary ids is empty: it "
        "acts nowhere"})
    EXPECT_NE(nowhere.output.find(entry), std::string::npos) << nowhere.output;
}

// A damping layer is part of the domain: a receiver in it records damped
// motion, which is said; one outside it gets no warning.
TEST(CommandLine, ReceiverInTheDampingLayerWarns)
{
  const auto scene = [](const std::string &receiver) {
    return "set Dimension = 2\n"
           "subsection Geometry\n set Lower corner = -8, -8\n"
           " set Upper corner = 8, 0\nend\n"
           "subsection SPH\n set Particle spacing = 0.5\nend\n"
           "subsection Surface load\n set Center = 0, 0\n"
           " set Time function = c6 bump\nend\n"
           "subsection Boundary conditions\n set Transmitting = 0, 1, 2\n"
           " set Damping layer width = 1\nend\n"
           "subsection Receivers\n set Points = " +
           receiver + "\nend\n";
  };
  const auto inside = run("--validate -", scene("7.5, 0"));
  EXPECT_EQ(inside.status, 0) << inside.output;
  EXPECT_NE(inside.output.find("Warning: receiver 0 at (7.5, 0) lies in the "
                               "damping layer (d = "),
            std::string::npos)
    << inside.output;
  const auto outside = run("--validate -", scene("2, 0"));
  EXPECT_EQ(outside.status, 0) << outside.output;
  EXPECT_EQ(outside.output.find("Warning"), std::string::npos)
    << outside.output;
}

// The receiver series start at the initial state (the body at rest: v = 0
// exactly, where the mean of the half steps read -0.006 with the triangle
// pulse's kink at t = 0) and end exactly at End time (the running sum of dt
// ended at 0.99999999999999978); without receivers the plot is skipped for
// that reason, not for a missing matplotlib.
TEST(CommandLine, ReceiverSeriesStartAtRestAndEndAtEndTime)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_ends_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string output =
    "subsection Output\n set Directory = " + dir.string() + "\nend\n";
  const auto r =
    run("-",
        scene_with("subsection Time\n set End time = 0.7\nend\n" + output));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "sph" / "receivers.csv");
  std::string   header, first, line, last;
  std::getline(in, header);
  std::getline(in, first);
  while (std::getline(in, line))
    last = line;
  const auto fields = [](const std::string &text) {
    std::vector<std::string> f;
    std::stringstream        s(text);
    std::string              part;
    while (std::getline(s, part, ','))
      f.push_back(part);
    return f;
  };
  const auto f0 = fields(first), f1 = fields(last);
  ASSERT_EQ(f0.size(), 11u) << header; // receiver,x,y,z,t,ux,..,vz
  for (unsigned int c = 8; c < 11; ++c)
    EXPECT_EQ(std::stod(f0[c]), 0.0) << header << "\n" << first;
  EXPECT_EQ(std::stod(f1[4]), 0.7) << last;
  std::filesystem::remove_all(dir);

  const auto none =
    run("-",
        scene_with("subsection Time\n set End time = 0.2\nend\n"
                   "subsection Receivers\n set Points =\nend\n" +
                   output));
  ASSERT_EQ(none.status, 0) << none.output;
  EXPECT_NE(none.output.find("Plot skipped (no receivers)"), std::string::npos)
    << none.output;
  std::filesystem::remove_all(dir);
}

// Edge cases of the error measures, each of which lost or spoiled the
// results before: (a) a receiver whose window (the reflection from a
// nearby side, 0.29) holds fewer than two samples of the Interval 0.5 grid
// threw after the run and removed everything; now it gets a note and no
// error, the others keep theirs. (b) SW4's surface measure compared a free
// bottom's points with the top's exact u_y (relative error 1); they are left
// out, so the measure equals that of the scene with a transmitting bottom
// (nothing from the bottom reaches the top by t = 2). (c) The surface
// measure needs no receiver on the surface.
TEST(CommandLine, ErrorMeasureEdgeCases)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_edges_" + std::to_string(::getpid()));
  const std::string base =
    "set Dimension = 2\nsubsection SPH\n set Particle spacing = 0.25\n"
    "end\nsubsection Output\n set Directory = " +
    dir.string() + "\n set Plot = false\nend\n";
  const auto lines_of = [&](const std::string &file) {
    std::ifstream            in(dir / file);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
      lines.push_back(line);
    return lines;
  };

  std::filesystem::remove_all(dir);
  const auto short_window =
    run("-",
        base + "subsection Surface load\n set Center = 3, 0\nend\n"
               "subsection Receivers\n set Points = 3, 0; 3.4, 0; 3.5, 0\n"
               " set Interval = 0.5\nend\n"
               "subsection Time\n set End time = 3\nend\n");
  ASSERT_EQ(short_window.status, 0) << short_window.output;
  // (3.4, 0): the reflection from x = 3.5 arrives at 0.6 / c_p = 0.346.
  EXPECT_NE(short_window.output.find("receiver 1 at (3.4, 0): its error "
                                     "window [0, 0.346"),
            std::string::npos)
    << short_window.output;
  // (3.5, 0), on the edge of the top face: no reference at all.
  EXPECT_NE(short_window.output.find(
              "Note: receiver 2 at (3.5, 0) is on the edge of the top face, "
              "where another face meets it: the half-space solution is not "
              "its reference, no error."),
            std::string::npos)
    << short_window.output;
  unsigned int rows_0 = 0, rows_1 = 0, rows_2 = 0;
  for (const auto &line : lines_of("errors.csv"))
    {
      rows_0 += line.rfind("sph,0,", 0) == 0;
      rows_1 += line.rfind("sph,1,", 0) == 0;
      rows_2 += line.rfind("sph,2,", 0) == 0;
    }
  EXPECT_EQ(rows_0, 2u);
  EXPECT_EQ(rows_1, 0u);
  EXPECT_EQ(rows_2, 0u);

  std::vector<std::vector<std::string>> surface;
  for (const std::string bottom :
       {" set Free = 2, 3\n set Transmitting = 0, 1\n",
        " set Free = 3\n set Transmitting = 0, 1, 2\n",
        " set Free = 3\n set Transmitting = 0, 1, 2\n"})
    {
      std::filesystem::remove_all(dir);
      const bool buried = surface.size() == 2;
      const auto r      = run("-",
                         base + "subsection Boundary conditions\n" + bottom +
                           "end\nsubsection Time\n set End time = 2\nend\n"
                                "subsection Receivers\n set Surface times = 1, 2\n" +
                           (buried ? " set Points = 0, -1\n" : "") + "end\n");
      ASSERT_EQ(r.status, 0) << r.output;
      surface.push_back(lines_of("surface_errors.csv"));
      ASSERT_EQ(surface.back().size(), 3u) << r.output; // header, 2 times
    }
  for (unsigned int i = 1; i < 3; ++i)
    {
      std::cout << "[measured] surface errors, free bottom: " << surface[0][i]
                << "; transmitting bottom: " << surface[1][i] << "\n";
      EXPECT_EQ(surface[0][i], surface[1][i]);
      EXPECT_EQ(surface[2][i], surface[1][i]);
    }
  std::filesystem::remove_all(dir);
}

// A receiver below the free surface has no exact solution: it gets no
// error and a note, and the receivers on the surface keep theirs (one
// such receiver removed the comparison for all of them).
TEST(CommandLine, ReceiversBelowTheSurfaceGetNoErrorOnly)
{
  const auto dir = std::filesystem::temp_directory_path() /
                   ("elastosph_cli_depth_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto r = run("-",
                     "set Dimension = 2\nsubsection Receivers\n"
                     " set Points = 0, -2; 2, 0\nend\nsubsection Time\n"
                     " set End time = 3\nend\nsubsection Output\n"
                     " set Directory = " +
                       dir.string() + "\n set Plot = false\nend\n");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("receiver 0 at (0, -2) is not on the free surface"),
            std::string::npos)
    << r.output;
  std::ifstream in(dir / "errors.csv");
  std::string   line;
  unsigned int  at_0 = 0, at_1 = 0;
  while (std::getline(in, line))
    {
      at_0 += line.rfind("sph,0,", 0) == 0;
      at_1 += line.rfind("sph,1,", 0) == 0;
    }
  EXPECT_EQ(at_0, 0u);
  EXPECT_EQ(at_1, 2u); // u_y and v_y
  std::filesystem::remove_all(dir);
  // Below a line force is not at it: no refusal for the buried receiver.
  const auto line_force =
    run("--validate -",
        "set Dimension = 2\nsubsection Surface load\n set Half width = 0\n"
        "end\nsubsection Receivers\n set Points = 0, -2; 2, 0\nend\n");
  EXPECT_EQ(line_force.status, 0) << line_force.output;
}
