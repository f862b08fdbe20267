#include <elastosph/analysis/benchmark_driver.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/stop_signal.h>
#include <elastosph/base/text.h>
#include <elastosph/scene/input_check.h>
#include <elastosph/scene/scene.h>
#include <elastosph/scene/simulation.h>

#include <deal.II/base/parameter_handler.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>
#include <fcntl.h>
#include <omp.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <limits>
#include <map>
#include <ostream>
#include <regex>
#include <sstream>
#include <thread>

extern char **environ;

namespace elastosph
{
  namespace
  {
    using Overrides = std::vector<std::pair<std::string, std::string>>;

    // "Section/Entry = value; ..." -> pairs; throws via @p fail.
    template <typename Fail>
    Overrides
    parse_overrides(const std::string &text, const Fail &fail)
    {
      Overrides result;
      for (const auto &item : split_list(text, ';'))
        {
          const auto eq = item.find('=');
          if (eq == std::string::npos)
            fail("'" + item +
                 "' is not of the form 'Section/Entry = value' (entries "
                 "are separated by ';').");
          const auto path  = split_list(item.substr(0, eq), '\n');
          const auto value = split_list(item.substr(eq + 1), '\n');
          if (path.empty())
            fail("'" + item + "' names no entry.");
          result.emplace_back(path.front(),
                              value.empty() ? std::string() : value.front());
        }
      return result;
    }

    std::string
    number_id(const double x)
    {
      std::ostringstream s;
      s << x;
      return s.str();
    }
  } // namespace

  const std::vector<std::pair<std::string, Overrides>> &
  benchmark_ablations()
  {
    // Each is the paper's scheme with one ingredient changed.
    static const std::vector<std::pair<std::string, Overrides>> list = {
      {"no deconvolution", {{"SPH/Deconvolution", "false"}}},
      {"no filter", {{"SPH/Filter coefficient", "0"}}},
      {"no volume correction", {{"SPH/Volume correction", "false"}}},
      {"no area correction", {{"SPH/Area correction", "false"}}},
      {"no kernel correction", {{"SPH/Kernel correction", "false"}}},
      {"no virtual particles", {{"SPH/Virtual layers", "0"}}},
      // The guard refuses it (growing boundary modes, doc/stability.md):
      // as an ablation it runs anyway, and the run-time check reports it.
      {"quintic spline",
       {{"SPH/Kernel", "quintic spline"},
        {"SPH/Allow unstable settings", "true"}}},
      {"wendland c2", {{"SPH/Kernel", "wendland c2"}}},
      {"wendland c4", {{"SPH/Kernel", "wendland c4"}}},
      {"h 1.2", {}},
      {"neighbour traction", {{"SPH/Traction quadrature", "neighbour"}}}};
    return list;
  }

  std::string
  BenchmarkConfiguration::id() const
  {
    std::string s = method + "_" + variant + "_" + number_id(resolution);
    for (auto &c : s)
      if (c == ' ' || c == '/')
        c = '-';
    return s;
  }

  std::string
  BenchmarkConfiguration::prm_lines() const
  {
    std::string text;
    for (const auto &o : overrides)
      {
        const auto path = split_list(o.first, '/');
        for (unsigned int i = 0; i + 1 < path.size(); ++i)
          text += "subsection " + path[i] + "\n";
        text += "set " + path.back() + " = " + o.second + "\n";
        for (unsigned int i = 0; i + 1 < path.size(); ++i)
          text += "end\n";
      }
    return text;
  }

  namespace
  {
    // The MPI launcher on the PATH (mpirun, else mpiexec), empty if none.
    // Its directory without symbolic links: Open MPI derives its
    // installation prefix from the path it was started as and refuses "/"
    // (from /bin/mpirun, with /bin a link to /usr/bin).
    std::string
    mpi_launcher()
    {
      const char *path = std::getenv("PATH");
      for (const auto &dir : split_list(path ? path : "", ':'))
        for (const char *name : {"mpirun", "mpiexec"})
          {
            const auto file = std::filesystem::path(dir) / name;
            if (access(file.c_str(), X_OK) == 0)
              {
                std::error_code ec;
                const auto      real = std::filesystem::canonical(dir, ec);
                return ec ? file.string() : (real / name).string();
              }
          }
      return "";
    }
  } // namespace

  unsigned int
  BenchmarkParameters::sph_threads()
  {
    return std::max(1, omp_get_max_threads());
  }

  unsigned int
  BenchmarkParameters::fem_ranks() const
  {
    // 0 without a launcher: one rank (the tables and the sweep's header say
    // so) rather than no sweep.
    if (fem_ranks_entry == 0)
      return launcher.empty() ? 1 : sph_threads();
    return fem_ranks_entry;
  }

  void
  BenchmarkParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Benchmark");
    prm.declare_entry("Scene",
                      "",
                      Patterns::Anything(),
                      "The base scene file (relative to the sweep file; a "
                      "sweep read from standard input: to the working "
                      "directory). Every configuration is this scene plus "
                      "its own overrides.");
    prm.declare_entry("Name",
                      "",
                      Patterns::Anything(),
                      "Name of the tables: <Directory>/<Name>.csv, .md, .png. "
                      "Empty: the base scene's file name without .prm.");
    prm.declare_entry("Directory",
                      "doc/benchmarks",
                      Patterns::Anything(),
                      "Where the table, markdown and plot are written "
                      "(relative to the working directory).");
    prm.declare_entry("Work directory",
                      "",
                      Patterns::Anything(),
                      "Output directory of the individual runs (one "
                      "subdirectory each, with the run's log, named after "
                      "the configuration and replaced by its next run). "
                      "Empty: output/benchmarks/<Name>.");
    prm.declare_entry("Quick",
                      "false",
                      Patterns::Bool(),
                      "Run only the first resolution of each series and the "
                      "first ablation (the CI check that the driver works).");
    prm.declare_entry("Quick end time",
                      "0",
                      Patterns::Double(0.0),
                      "In quick mode, the end time of every run (0: the "
                      "scene's).");
    prm.declare_entry("Run time limit",
                      "0",
                      Patterns::Double(0.0),
                      "Wall-clock limit of each run in seconds (0: none), "
                      "counted from the start of its process (with FEM "
                      "ranks > 1 mpirun's start-up included). A run past it "
                      "is stopped (SIGTERM, then SIGKILL after 5 s), its "
                      "row marked 'timed out', and the sweep goes on with "
                      "the next configuration.");
    prm.declare_entry("Overrides",
                      "",
                      Patterns::Anything(),
                      "Scene entries changed for every configuration, "
                      "'Section/Entry = value' separated by ';', e.g. "
                      "'Surface load/Time function = c6 bump'.");
    prm.declare_entry("Receivers",
                      "",
                      Patterns::Anything(),
                      "Receiver points of every configuration, 'x, y, z' "
                      "separated by ';' (replaces the scene's Receivers / "
                      "Points, which the Overrides cannot carry). The first "
                      "gives the 'err centre' column, the worst of the others "
                      "the 'err outside' column; the tables list each one's "
                      "error and observed order. Empty: the base scene's.");
    prm.declare_entry(
      "SPH runs",
      "paper: 0.5, 0.25; consistent: 0.5, 0.25",
      Patterns::Anything(),
      "SPH series: 'scheme: spacing, spacing, ...' separated by ';', each "
      "from coarse to fine; 'summation by parts order 4' is the default "
      "scheme with Summation by parts order = 4, 'summation by parts highest "
      "order' the default scheme with Summation by parts closure = highest "
      "order, a scheme name followed by ' leapfrog' runs with Time / "
      "Integrator = leapfrog. Each configuration sets these three entries "
      "(to the defaults where its name says nothing), whatever the base "
      "scene sets. The ratio h / spacing of the base scene is kept.");
    prm.declare_entry("FEM runs",
                      "1: 0.5; 2: 0.5",
                      Patterns::Anything(),
                      "FEM series: 'degree: cell size, ...' separated by ';', "
                      "each from coarse to fine.");
    prm.declare_entry("Ablation spacing",
                      "0.5",
                      Patterns::Double(0.0),
                      "Particle spacing of the ablations of the paper's "
                      "scheme.");
    prm.declare_entry(
      "FEM ranks",
      "0",
      Patterns::Integer(0),
      "MPI ranks of every FEM run (started with mpirun; the FEM solver "
      "runs one thread per rank, the SPH solver OpenMP threads). 0: as "
      "many ranks as the SPH runs have threads (OMP_NUM_THREADS, else the "
      "cores), so that the two methods are timed on the same cores (one "
      "rank, with a note, when there is no mpirun or mpiexec on the PATH); "
      "1: one rank, without mpirun.");
    std::string names;
    for (const auto &a : benchmark_ablations())
      names += (names.empty() ? "" : ", ") + a.first;
    prm.declare_entry("Ablations",
                      "",
                      Patterns::Anything(),
                      "Comma list of variants of the paper's scheme, each with "
                      "one ingredient changed (h 1.2: h = 1.2 spacings). "
                      "Allowed: " +
                        names + ".");
    prm.leave_subsection();
  }

  void
  BenchmarkParameters::parse_parameters(dealii::ParameterHandler &prm,
                                        const std::string        &sweep_file,
                                        const std::string        &text)
  {
    const SceneSource source(scene_display_name(sweep_file), text);
    prm.enter_subsection("Benchmark");
    const auto fail_for = [&](const std::string &entry) {
      return [&, entry](const std::string &what) {
        throw InputError(source.where("Benchmark", entry) + ": entry '" +
                         entry + "' in subsection 'Benchmark': " + what);
      };
    };
    const auto base_dir = sweep_file == "-"
                            ? std::filesystem::path()
                            : std::filesystem::path(sweep_file).parent_path();
    scene_file          = prm.get("Scene");
    if (scene_file.empty())
      fail_for("Scene")("no base scene given.");
    if (std::filesystem::path(scene_file).is_relative())
      scene_file = (base_dir / scene_file).lexically_normal().string();
    if (!std::filesystem::exists(scene_file))
      fail_for("Scene")("the file '" + scene_file + "' does not exist.");
    name = prm.get("Name");
    if (name.empty())
      name = std::filesystem::path(scene_file).stem().string();
    directory      = prm.get("Directory");
    work_directory = prm.get("Work directory");
    if (work_directory.empty())
      work_directory = "output/benchmarks/" + name;
    quick          = prm.get_bool("Quick");
    quick_end_time = prm.get_double("Quick end time");
    run_time_limit = prm.get_double("Run time limit");
    overrides = parse_overrides(prm.get("Overrides"), fail_for("Overrides"));
    // Entries each configuration sets after the Overrides would silently
    // win over them.
    for (const auto &o : overrides)
      for (const char *own : {"Methods",
                              "SPH/Scheme",
                              "SPH/Particle spacing",
                              "SPH/Smoothing length",
                              "SPH/Summation by parts order",
                              "SPH/Summation by parts closure",
                              "Time/Integrator",
                              "FEM/Polynomial degree",
                              "FEM/Cell size",
                              "Output/Directory",
                              "Output/Plot",
                              "Output/Snapshot interval"})
        if (o.first == own)
          fail_for("Overrides")(
            "'" + o.first +
            "' is set by each configuration (SPH runs, FEM runs, Ablations "
            "and the driver's own output settings) and would be ignored; "
            "choose it there (the SPH runs' variant names choose the "
            "Integrator and the summation-by-parts order and closure; "
            "Smoothing length: the base scene's ratio to Particle spacing is "
            "kept).");
    receivers = prm.get("Receivers");
    if (!receivers.empty())
      {
        // Points of the base scene's dimension.
        const unsigned int dim = read_scene(scene_file).dimension;
        for (const auto &p : split_list(receivers, ';'))
          try
            {
              parse_numbers(p, "Receivers", dim);
            }
          catch (const InputError &)
            {
              fail_for("Receivers")(
                "'" + p + "' is not a point " +
                (dim == 3 ? "'x, y, z'" : "'x, y' (the scene is 2D)") +
                " (points are separated by ';').");
            }
      }

    const auto series = [&](const std::string &entry) {
      std::vector<std::pair<std::string, std::vector<double>>> result;
      for (const auto &item : split_list(prm.get(entry), ';'))
        {
          const auto colon = item.find(':');
          if (colon == std::string::npos)
            fail_for(entry)("'" + item +
                            "' is not of the form 'name: value, value'.");
          const auto          key = split_list(item.substr(0, colon), '\n');
          std::vector<double> values;
          try
            {
              values = parse_numbers(item.substr(colon + 1), entry);
            }
          catch (const InputError &)
            {
              fail_for(entry)("'" + item.substr(colon + 1) +
                              "' is not a list of numbers.");
            }
          if (key.empty() || values.empty())
            fail_for(entry)("'" + item + "' has no name or no values.");
          for (const double v : values)
            if (!(v > 0))
              fail_for(entry)("resolution " + format_number(v) +
                              " must be positive.");
          // Coarse to fine: the observed orders are taken between
          // neighbours in that order, and Quick runs the first (coarsest).
          for (std::size_t k = 1; k < values.size(); ++k)
            if (!(values[k] < values[k - 1]))
              fail_for(entry)("the resolutions of '" + key.front() +
                              "' must decrease (coarse to fine), got " +
                              format_number(values[k - 1]) + " then " +
                              format_number(values[k]) + ".");
          result.emplace_back(key.front(), values);
        }
      return result;
    };
    sph_runs = series("SPH runs");
    for (const auto &r : sph_runs)
      if ((r.first.find(" highest order") != std::string::npos ||
           r.first.find(" order ") != std::string::npos) &&
          r.first.rfind("summation by parts", 0) != 0)
        fail_for("SPH runs")("'" + r.first +
                             "': the order and 'highest order' variants are "
                             "those of 'summation by parts' only.");
    fem_runs.clear();
    for (const auto &s : series("FEM runs"))
      {
        char      *end = nullptr;
        const long p   = std::strtol(s.first.c_str(), &end, 10);
        if (*end != '\0' || p < 1 || p > 6)
          fail_for("FEM runs")("degree '" + s.first +
                               "' is not an integer from 1 to 6.");
        fem_runs.emplace_back(p, s.second);
      }
    ablation_spacing = prm.get_double("Ablation spacing");
    fem_ranks_entry  = prm.get_integer("FEM ranks");
    launcher         = mpi_launcher();
    if (fem_ranks() > 1 && !fem_runs.empty() && launcher.empty())
      fail_for("FEM ranks")(
        std::to_string(fem_ranks()) +
        " ranks need mpirun (or mpiexec) on the PATH, and neither was "
        "found; set FEM ranks = 1 to run the FEM configurations on one "
        "rank.");
    ablations = split_list(prm.get("Ablations"), ',');
    for (const auto &a : ablations)
      if (std::none_of(benchmark_ablations().begin(),
                       benchmark_ablations().end(),
                       [&a](const auto &b) { return b.first == a; }))
        {
          std::string names;
          for (const auto &b : benchmark_ablations())
            names += (names.empty() ? "" : ", ") + b.first;
          fail_for("Ablations")(
            "'" + a + "' is not an ablation; allowed: " + names + ".");
        }
    prm.leave_subsection();
  }

  std::vector<BenchmarkConfiguration>
  BenchmarkParameters::configurations() const
  {
    // h / spacing of the base scene is kept when the spacing changes.
    const Scene  base  = read_scene(scene_file);
    const double ratio = base.sph.h() / base.sph.particle_spacing;

    std::vector<BenchmarkConfiguration> list;
    const auto common = [&](BenchmarkConfiguration &c) {
      c.overrides.insert(c.overrides.begin(),
                         overrides.begin(),
                         overrides.end());
      if (!receivers.empty())
        c.overrides.emplace_back("Receivers/Points", receivers);
      c.overrides.emplace_back("Output/Plot", "false");
      c.overrides.emplace_back("Output/Snapshot interval", "0");
      if (quick && quick_end_time > 0)
        c.overrides.emplace_back("Time/End time",
                                 format_number(quick_end_time));
      c.overrides.emplace_back("Output/Directory",
                               work_directory + "/" + c.id());
      list.push_back(c);
    };
    const auto sph = [&](const std::string &scheme,
                         const std::string &variant,
                         const double       spacing,
                         const double       h_ratio,
                         const Overrides   &extra) {
      BenchmarkConfiguration c;
      c.method         = "sph";
      c.variant        = variant;
      c.resolution     = spacing;
      c.h_over_spacing = h_ratio;
      c.overrides      = {{"Methods", "sph"},
                          {"SPH/Scheme", scheme},
                          {"SPH/Particle spacing", format_number(spacing)},
                          // A base scene's default h (the particles'
                          // spacing: on a Gmsh mesh up to half the
                          // requested one) stays the default, unless the
                          // configuration has its own ratio (h 1.2).
                          {"SPH/Smoothing length",
                      base.sph.smoothing_length > 0 ||
                          std::abs(h_ratio - ratio) > 1e-12
                             ? format_number(h_ratio * spacing)
                             : std::string("0")}};
      c.overrides.insert(c.overrides.end(), extra.begin(), extra.end());
      common(c);
    };
    // The program's defaults of the entries the variant names choose.
    dealii::ParameterHandler defaults;
    Scene::declare_parameters(defaults);
    const auto default_of = [&defaults](const std::string &subsection,
                                        const std::string &entry) {
      defaults.enter_subsection(subsection);
      const std::string value = defaults.get(entry);
      defaults.leave_subsection();
      return value;
    };
    const std::string default_integrator = default_of("Time", "Integrator"),
                      default_closure =
                        default_of("SPH", "Summation by parts closure"),
                      default_order =
                        default_of("SPH", "Summation by parts order");
    for (const auto &s : sph_runs)
      {
        // Variants of a scheme: '<scheme> leapfrog' (Time/Integrator =
        // leapfrog), 'summation by parts highest order' (Summation by parts
        // closure = highest order) and 'summation by parts order q'.
        std::string scheme = s.first;
        Overrides   extra;
        const auto  strip = [&scheme](const std::string &suffix) {
          if (scheme.size() <= suffix.size() ||
              scheme.compare(scheme.size() - suffix.size(),
                             suffix.size(),
                             suffix) != 0)
            return false;
          scheme.resize(scheme.size() - suffix.size());
          return true;
        };
        // Each variant sets every entry the variant names choose, to the
        // program's default where the name does not say otherwise: a base
        // scene's own Integrator or order would make the rows' labels lie.
        extra.emplace_back("Time/Integrator",
                           strip(" leapfrog") ? "leapfrog"
                                              : default_integrator);
        const std::string sbp = "summation by parts", tag = sbp + " order ";
        const std::string closure =
          strip(" highest order") ? "highest order" : default_closure;
        std::string order = default_order;
        if (scheme.rfind(tag, 0) == 0)
          {
            order  = scheme.substr(tag.size());
            scheme = sbp;
          }
        if (scheme == sbp)
          {
            extra.emplace_back("SPH/Summation by parts closure", closure);
            extra.emplace_back("SPH/Summation by parts order", order);
          }
        for (unsigned int i = 0; i < (quick ? 1u : s.second.size()); ++i)
          sph(scheme, s.first, s.second[i], ratio, extra);
      }
    for (unsigned int i = 0;
         i < (quick ? std::min<std::size_t>(1, ablations.size())
                    : ablations.size());
         ++i)
      for (const auto &a : benchmark_ablations())
        if (a.first == ablations[i])
          {
            Overrides extra = a.second;
            extra.emplace_back("Time/Integrator", default_integrator);
            sph("paper",
                "paper " + a.first,
                ablation_spacing,
                a.first == "h 1.2" ? 1.2 : ratio,
                extra);
          }
    for (const auto &f : fem_runs)
      for (unsigned int i = 0; i < (quick ? 1u : f.second.size()); ++i)
        {
          BenchmarkConfiguration c;
          c.method     = "fem";
          c.variant    = "q" + std::to_string(f.first);
          c.resolution = f.second[i];
          c.degree     = f.first;
          c.overrides  = {{"Methods", "fem"},
                          {"FEM/Polynomial degree", std::to_string(f.first)},
                          {"FEM/Cell size", format_number(f.second[i])}};
          common(c);
        }
    return list;
  }

  namespace
  {
    // What one run measured (NaN where it did not get that far).
    struct BenchmarkRow
    {
      BenchmarkConfiguration config;
      std::string            status   = "ok";
      double                 n_points = NAN, n_steps = NAN, dt = NAN;
      double                 setup_s = NAN, solve_s = NAN, total_s = NAN;
      double                 peak_mb = NAN, wall_s = NAN;
      double                 err_centre = NAN, err_outside = NAN, err_max = NAN;
      /// Relative L2 error of v_z at each receiver, in the scene's order.
      std::vector<double> receiver_errors;
      /// SW4's surface measure per time (Receivers/Surface times).
      std::map<double, double> surface;
    };

    // A signal that asks the driver to stop (Ctrl-C, kill) while a run is
    // going: the run is in its own process group, which the terminal's
    // Ctrl-C does not reach, so the driver passes it on (run_child).
    volatile std::sig_atomic_t stop_signal = 0;

    void
    remember_stop_signal(const int signal)
    {
      stop_signal = signal;
    }

    struct ChildResult
    {
      int    rc      = 0;
      double peak_mb = NAN;
      /// Stopped at the sweep's Run time limit.
      bool timed_out = false;
    };

    // Run @p program on @p scene_file in a child process with its output
    // in @p log, on @p ranks MPI ranks (started with @p launcher when more
    // than one), stopped after @p time_limit seconds (0: none); returns the
    // exit status and wait4's peak memory (with ranks: the largest rank's).
    // That peak starts at the driver's own resident size at the fork, so a
    // run's summary, which reports the run's own high-water mark summed
    // over its ranks, replaces it (read_summary); wait4's is kept for runs
    // that write none.
    ChildResult
    run_child(const std::string &program,
              const std::string &scene_file,
              const std::string &log,
              const unsigned int ranks,
              const std::string &launcher,
              const double       time_limit)
    {
      std::vector<std::string> args = {program, scene_file};
      // The driver's own environment, without MPI's variables, which it has
      // when it runs under a launcher itself (the driver starts MPI only
      // then): a launcher that inherits them takes itself for a nested one
      // (Open MPI's mpirun then exits with status 1 at once, without a
      // message).
      std::vector<std::string> env;
      for (char **e = environ; *e != nullptr; ++e)
        {
          const std::string v(*e);
          if (ranks <= 1 ||
              (v.rfind("OMPI_", 0) != 0 && v.rfind("PMIX_", 0) != 0 &&
               v.rfind("PRTE_", 0) != 0))
            env.push_back(v);
        }
      if (ranks > 1)
        {
          args.insert(args.begin(), {launcher, "-np", std::to_string(ranks)});
          if (ranks > std::thread::hardware_concurrency())
            args.insert(args.begin() + 3, "--oversubscribe");
          // Open MPI refuses root unless told (CI and containers run as
          // root).
          if (geteuid() == 0)
            {
              env.push_back("OMPI_ALLOW_RUN_AS_ROOT=1");
              env.push_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
            }
        }
      // The log starts with the command, so that a run that fails before
      // writing anything still says what was run.
      {
        std::ofstream head(log);
        head << "Command:";
        for (const auto &a : args)
          head << ' ' << a;
        head << "\n";
      }
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(&actions,
                                       1,
                                       log.c_str(),
                                       O_WRONLY | O_CREAT | O_APPEND,
                                       0644);
      posix_spawn_file_actions_adddup2(&actions, 1, 2);
      // No terminal input: the scene is a file, and mpirun, which passes
      // its standard input on to rank 0, would be stopped (SIGTTIN) reading
      // a terminal from the background process group below.
      posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
      // The run and everything it starts (mpirun's ranks) in a process
      // group of its own, so that one kill(-pid) stops all of them.
      posix_spawnattr_t attributes;
      posix_spawnattr_init(&attributes);
      posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
      posix_spawnattr_setpgroup(&attributes, 0);
      std::vector<char *> argv, envp;
      for (auto &a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      for (auto &e : env)
        envp.push_back(e.data());
      envp.push_back(nullptr);
      // Caught from before the start, so that none is lost in between (the
      // child starts with the default actions: exec resets caught signals).
      // A signal the driver ignores (SIGHUP under nohup) stays ignored.
      const CaughtSignals caught(remember_stop_signal,
                                 {SIGINT, SIGTERM, SIGHUP, SIGQUIT},
                                 0);
      pid_t               pid = 0;
      const int           err = posix_spawn(&pid,
                                  args.front().c_str(),
                                  &actions,
                                  &attributes,
                                  argv.data(),
                                  envp.data());
      posix_spawn_file_actions_destroy(&actions);
      posix_spawnattr_destroy(&attributes);
      if (err != 0)
        {
          caught.restore();
          throw std::runtime_error("could not start '" + args.front() + "'");
        }
      int           status = 0;
      struct rusage usage
      {};
      // Polled every 5 ms: at the time limit, or when the driver is asked to
      // stop, the run's group gets SIGTERM (every 0.25 s), and SIGKILL 5 s
      // later if it is still there.
      const auto start   = std::chrono::steady_clock::now();
      const auto elapsed = [&start]() {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                             start)
          .count();
      };
      ChildResult result;
      double      kill_at = -1, term_at = -1;
      bool        killed = false;
      pid_t       waited = 0;
      for (;;)
        {
          waited = wait4(pid, &status, WNOHANG, &usage);
          if (waited < 0 && errno == EINTR)
            continue;
          if (waited != 0)
            break;
          const bool past_limit =
            time_limit > 0 && !result.timed_out && elapsed() > time_limit;
          if (kill_at < 0 && (past_limit || stop_signal != 0))
            {
              result.timed_out = past_limit;
              kill(-pid, SIGTERM);
              kill_at = elapsed() + 5;
              term_at = elapsed();
            }
          else if (kill_at >= 0 && !killed && elapsed() > kill_at)
            {
              kill(-pid, SIGKILL);
              killed = true;
            }
          else if (kill_at >= 0 && !killed && elapsed() > term_at + 0.25)
            {
              // Again, for what the group started since (mpirun's ranks
              // when it was stopped while starting them).
              kill(-pid, SIGTERM);
              term_at = elapsed();
            }
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
      caught.restore();
      // What the group started and left behind when its leader went on the
      // first SIGTERM (mpirun's ranks): gone too (nothing if none is left).
      if (kill_at >= 0)
        kill(-pid, SIGKILL);
      if (waited != pid)
        throw std::runtime_error("lost the run of '" + args.front() +
                                 "' (wait4 failed)");
      // Asked to stop: the run is gone, now the driver goes the same way
      // (the tables hold every run that finished); should the signal's
      // previous action return, the sweep stops by an exception instead.
      if (const int signal = stop_signal; signal != 0)
        {
          stop_signal = 0;
          raise(signal);
          throw std::runtime_error(std::string("stopped by signal ") +
                                   strsignal(signal));
        }
      if (result.timed_out)
        std::ofstream(log, std::ios::app)
          << "\nStopped by the benchmark driver after " << elapsed()
          << " s: past Benchmark/Run time limit = " << time_limit << " s.\n";
      // A signal as minus its number (-9 = SIGKILL, e.g. out of memory):
      // exit statuses above 128 may be a launcher's own (mpirun's 255).
      result.rc      = WIFEXITED(status)     ? WEXITSTATUS(status)
                       : WIFSIGNALED(status) ? -WTERMSIG(status)
                                             : 128;
      result.peak_mb = usage.ru_maxrss / 1024.0;
      return result;
    }

    void
    read_summary(const std::string &file, BenchmarkRow &row)
    {
      namespace pt = boost::property_tree;
      pt::ptree tree;
      pt::read_json(file, tree);
      const auto &c = row.config;
      // The two summaries name the same figures differently.
      const bool sph = c.method == "sph";
      const auto key = [sph](const char *sph_key, const char *fem_key) {
        return std::string(sph ? sph_key : fem_key);
      };
      row.peak_mb   = tree.get<double>("peak_memory_mb", row.peak_mb);
      const auto &s = tree.get_child(c.method);
      row.n_points  = s.get<double>(key("particles", "n_dofs"));
      row.n_steps   = s.get<double>(key("steps", "n_steps"));
      row.dt        = s.get<double>(key("dt", "time_step"));
      row.setup_s   = s.get<double>(key("setup_s", "setup_seconds"));
      row.solve_s   = s.get<double>(key("stepping_s", "stepping_seconds"));
      row.total_s   = row.setup_s + row.solve_s +
                    s.get<double>(key("output_s", "output_seconds"), 0.0);
      // Vertical-velocity errors (v_z; 2D: v_y) of the method's own output
      // (SPH: deconvolved when on). An undefined error (null in the JSON:
      // the reference vanishes over the window) is NaN here, and so is the
      // worst error it enters.
      const std::string vertical =
        tree.get<int>("dimension", 3) == 2 ? "vy" : "vz";
      const auto worse = [](const double a, const double b) {
        return std::isnan(a) || std::isnan(b) ? NAN : std::max(a, b);
      };
      double outside = -1, worst = -1;
      for (const auto &e : tree.get_child("errors"))
        {
          const auto &r = e.second;
          if (r.get<std::string>("method") != c.method ||
              r.get<std::string>("component") != vertical)
            continue;
          const double l2 = r.get<double>("rel_l2", NAN);
          const auto   i  = r.get<unsigned int>("receiver");
          if (row.receiver_errors.size() <= i)
            row.receiver_errors.resize(i + 1, NAN);
          row.receiver_errors[i] = l2;
          if (i == 0)
            row.err_centre = l2;
          else
            outside = worse(outside, l2);
          worst = worse(worst, r.get<double>("rel_max", NAN));
        }
      if (const auto surface = tree.get_child_optional("surface_errors"))
        for (const auto &e : *surface)
          if (e.second.get<std::string>("method") == c.method)
            row.surface[e.second.get<double>("time")] =
              e.second.get<double>("relative", NAN);
      if (!(outside < 0))
        row.err_outside = outside;
      if (!(worst < 0))
        row.err_max = worst;
    }

    // The .csv and .md tables of the rows so far (after each run, so that
    // an interrupted sweep leaves both tables of the finished runs).
    void
    write_tables(const BenchmarkParameters       &sweep,
                 const std::vector<BenchmarkRow> &rows)
    {
      std::filesystem::create_directories(sweep.directory);
      const std::string   base = sweep.directory + "/" + sweep.name;
      std::vector<double> surface_times;
      for (const auto &r : rows)
        for (const auto &e : r.surface)
          if (std::find(surface_times.begin(), surface_times.end(), e.first) ==
              surface_times.end())
            surface_times.push_back(e.first);
      std::sort(surface_times.begin(), surface_times.end());
      std::size_t n_receivers = 0;
      for (const auto &r : rows)
        n_receivers = std::max(n_receivers, r.receiver_errors.size());
      const auto receiver_error = [](const BenchmarkRow &r,
                                     const std::size_t   i) {
        return i < r.receiver_errors.size() ? r.receiver_errors[i] : NAN;
      };
      const auto surface_value = [](const BenchmarkRow &r, const double t) {
        const auto it = r.surface.find(t);
        return it == r.surface.end() ? NAN : it->second;
      };
      {
        // Written to a temporary and renamed: an interrupted sweep leaves
        // the rows finished so far, never half a file.
        std::ofstream csv(base + ".csv.tmp");
        csv << "method,variant,spacing_or_cell,h_over_spacing,degree,"
               "n_particles_or_dofs,n_steps,dt,setup_s,solve_s,total_s,"
               "peak_memory_mb,err_centre,err_outside,err_max";
        for (const double t : surface_times)
          csv << ",surface_err_t" << t;
        for (std::size_t i = 0; i < n_receivers; ++i)
          csv << ",err_receiver_" << i;
        csv << ",wall_s,status\n" << std::setprecision(6);
        // Counts in full (setprecision(6) wrote 1442897 as 1.4429e+06).
        const auto count = [](const double x) {
          return std::isfinite(x) ? std::to_string(std::llround(x))
                                  : std::string("nan");
        };
        for (const auto &r : rows)
          {
            csv << r.config.method << "," << r.config.variant << ","
                << r.config.resolution << "," << r.config.h_over_spacing << ","
                << r.config.degree << "," << count(r.n_points) << ","
                << count(r.n_steps) << "," << r.dt << "," << r.setup_s << ","
                << r.solve_s << "," << r.total_s << "," << r.peak_mb << ","
                << r.err_centre << "," << r.err_outside << "," << r.err_max;
            for (const double t : surface_times)
              csv << "," << surface_value(r, t);
            for (std::size_t i = 0; i < n_receivers; ++i)
              csv << "," << receiver_error(r, i);
            csv << "," << r.wall_s << "," << r.status << "\n";
          }
        close_checked(csv, base + ".csv.tmp");
      }
      std::filesystem::rename(base + ".csv.tmp", base + ".csv");
      std::ostringstream md;
      md << "| method | variant | spacing / cell | h/s | p | particles / DoFs "
            "| steps | set-up s | solve s | total s | peak MB | err centre "
            "| err outside | err max |";
      for (const double t : surface_times)
        md << " SW4 err t = " << t << " |";
      md
        << " status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|";
      for (unsigned int i = 0; i < surface_times.size(); ++i)
        md << "---|";
      md << "---|\n" << std::setprecision(3);
      for (const auto &r : rows)
        {
          md << "| " << r.config.method << " | " << r.config.variant << " | "
             << r.config.resolution << " | " << r.config.h_over_spacing << " | "
             << r.config.degree << " | " << std::setprecision(8) << r.n_points
             << std::setprecision(3) << " | " << r.n_steps << " | " << r.setup_s
             << " | " << r.solve_s << " | " << r.total_s << " | " << r.peak_mb
             << " | " << r.err_centre << " | " << r.err_outside << " | "
             << r.err_max << " |";
          for (const double t : surface_times)
            md << " " << surface_value(r, t) << " |";
          md << " " << r.status << " |\n";
        }
      md << "\nCores: the SPH runs use " << BenchmarkParameters::sph_threads()
         << " OpenMP thread(s), the FEM runs " << sweep.fem_ranks()
         << " MPI rank(s) of one thread (Benchmark / FEM ranks).\n";
      const auto write_md = [&]() {
        std::ofstream out(base + ".md.tmp");
        out << md.str();
        close_checked(out, base + ".md.tmp");
        std::filesystem::rename(base + ".md.tmp", base + ".md");
      };
      // Consecutive rows of one series, both ok: the steps with an order.
      const auto is_step = [&rows](const std::size_t k) {
        const auto &a = rows[k - 1], &b = rows[k];
        return a.config.method == b.config.method &&
               a.config.variant == b.config.variant &&
               b.config.resolution < a.config.resolution && a.status == "ok" &&
               b.status == "ok";
      };
      bool any_step = false;
      for (std::size_t k = 1; k < rows.size(); ++k)
        any_step = any_step || is_step(k);
      // No table of orders without a step (a quick sweep runs one
      // resolution per series).
      if (n_receivers == 0 || !any_step)
        return write_md();
      // Per receiver: the error and the observed order log(e_coarse /
      // e_fine) / log(r_coarse / r_fine) between consecutive resolutions of
      // a series (the convergence target reads these).
      const Scene sweep_scene =
        read_scene(sweep.scene_file,
                   sweep.receivers.empty()
                     ? std::string()
                     : "subsection Receivers\nset Points = " + sweep.receivers +
                         "\nend\n");
      md << "\nObserved orders of the "
         << (sweep_scene.dimension == 2 ? "v_y" : "v_z")
         << " error per receiver (receiver 0 is "
            "'err centre'; 'worst outside' is the lowest order of the "
            "others). Receivers:";
      const auto &points = sweep_scene.receivers.points;
      for (std::size_t i = 0; i < points.size(); ++i)
        {
          md << (i ? "," : "") << " r" << i << " = (";
          for (std::size_t d = 0; d < points[i].size(); ++d)
            md << (d ? ", " : "") << points[i][d];
          md << ")";
        }
      md << ".\n\n| method | variant | step |";
      for (std::size_t i = 0; i < n_receivers; ++i)
        md << " r" << i << " |";
      md << " worst outside |\n|---|---|---|";
      for (std::size_t i = 0; i <= n_receivers; ++i)
        md << "---|";
      md << "\n" << std::setprecision(3);
      for (std::size_t k = 1; k < rows.size(); ++k)
        {
          if (!is_step(k))
            continue;
          const auto &a = rows[k - 1], &b = rows[k];
          md << "| " << b.config.method << " | " << b.config.variant << " | "
             << a.config.resolution << " -> " << b.config.resolution << " |";
          double worst = INFINITY;
          for (std::size_t i = 0; i < n_receivers; ++i)
            {
              const double order =
                std::log(receiver_error(a, i) / receiver_error(b, i)) /
                std::log(a.config.resolution / b.config.resolution);
              md << " " << order << " |";
              if (i > 0 && std::isfinite(order))
                worst = std::min(worst, order);
            }
          md << " " << worst << " |\n";
        }
      write_md();
    }
  } // namespace

  void
  print_benchmark_parameters(std::ostream &out)
  {
    dealii::ParameterHandler prm;
    BenchmarkParameters::declare_parameters(prm);
    prm.print_parameters(out, dealii::ParameterHandler::PRM);
  }

  BenchmarkParameters
  read_sweep(const std::string &sweep_file)
  {
    dealii::ParameterHandler prm;
    BenchmarkParameters::declare_parameters(prm);
    const std::string text = read_scene_text(sweep_file, "sweep");
    // The name in the messages ("-": "<stdin>").
    const std::string name = scene_display_name(sweep_file);
    {
      // A scene given for a sweep: say so, not "no entry Dimension".
      if (!std::regex_search(
            text,
            std::regex(
              "(^|\\n)[ \\t]*subsection[ \\t]+Benchmark[ \\t\\r]*(#|\\n|$)",
              std::regex::icase)))
        throw InputError(name +
                         " is not a sweep file: it has no 'subsection "
                         "Benchmark' (elastosph --print-benchmark-parameters "
                         "lists its entries; a scene runs without "
                         "--benchmark).");
      std::istringstream text_in(text);
      try
        {
          prm.parse_input(text_in, name, "", false);
        }
      catch (const dealii::ExceptionBase &e)
        {
          std::ostringstream msg;
          e.print_info(msg);
          throw InputError(parse_error_message(prm, text, name, msg.str()));
        }
    }
    BenchmarkParameters sweep;
    sweep.parse_parameters(prm, sweep_file, text);
    const auto configs = sweep.configurations();
    if (configs.empty())
      throw InputError(name +
                       ": subsection 'Benchmark': SPH runs, FEM runs and "
                       "Ablations are all empty: there is nothing to run.");

    // Check every scene first: a bad configuration stops the sweep before
    // anything runs.
    for (const auto &c : configs)
      try
        {
          std::ostringstream report;
          validate_scene(read_scene(sweep.scene_file, c.prm_lines()), report);
        }
      catch (const InputError &e)
        {
          throw InputError(name + ": configuration " + c.id() +
                           " (base scene " + sweep.scene_file +
                           " plus its overrides) is invalid: " + e.what());
        }
    return sweep;
  }

  void
  run_benchmark(const std::string &sweep_file,
                const std::string &program,
                std::ostream      &out)
  {
    const BenchmarkParameters sweep   = read_sweep(sweep_file);
    const auto                configs = sweep.configurations();
    const std::string         vertical =
      read_scene(sweep.scene_file).dimension == 2 ? "v_y" : "v_z";

    out << "Benchmark " << sweep.name << ": " << configs.size()
        << (configs.size() == 1 ? " configuration of " : " configurations of ")
        << sweep.scene_file << (sweep.quick ? " (quick)" : "") << "; SPH on "
        << BenchmarkParameters::sph_threads() << " OpenMP thread(s), FEM on "
        << sweep.fem_ranks() << " MPI rank(s)\n";
    if (sweep.fem_ranks_entry == 0 && sweep.launcher.empty() &&
        BenchmarkParameters::sph_threads() > 1 && !sweep.fem_runs.empty())
      out << "  Note: no mpirun (or mpiexec) on the PATH, so FEM runs on one "
             "core against SPH's "
          << BenchmarkParameters::sph_threads()
          << " threads: compare their times with that in mind (install "
             "openmpi-bin, or set OMP_NUM_THREADS=1).\n";
    // The tables are rewritten after each run; an earlier sweep's plot
    // would stand beside them until the end.
    const std::string base = sweep.directory + "/" + sweep.name;
    std::error_code   stale;
    std::filesystem::remove(base + ".png", stale);
    std::vector<BenchmarkRow> rows;
    for (unsigned int i = 0; i < configs.size(); ++i)
      {
        BenchmarkRow row;
        row.config            = configs[i];
        const std::string dir = sweep.work_directory + "/" + configs[i].id();
        // The folder holds this sweep's run alone: a run that fails would
        // put an earlier sweep's results back there, next to its log.
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
        std::filesystem::create_directories(dir);
        {
          std::ofstream scene(dir + "/scene.prm");
          std::ifstream base(sweep.scene_file);
          scene << base.rdbuf() << "\n# Overrides of the benchmark\n"
                << configs[i].prm_lines();
          close_checked(scene, dir + "/scene.prm");
        }
        out << "  [" << i + 1 << "/" << configs.size() << "] "
            << configs[i].id() << " ... " << std::flush;
        const auto        start = std::chrono::steady_clock::now();
        const ChildResult child =
          run_child(program,
                    dir + "/scene.prm",
                    dir + "/log.txt",
                    configs[i].method == "fem" ? sweep.fem_ranks() : 1,
                    sweep.launcher,
                    sweep.run_time_limit);
        const int rc = child.rc;
        row.wall_s   = std::chrono::duration<double>(
                       std::chrono::steady_clock::now() - start)
                       .count();
        row.peak_mb = child.peak_mb;
        // A run that finished as the limit passed (past its time loop,
        // writing) is a result.
        if (child.timed_out && rc != 0)
          row.status =
            "timed out (limit " + format_number(sweep.run_time_limit) + " s)";
        else if (rc == 0)
          {
            try
              {
                read_summary(dir + "/summary.json", row);
              }
            catch (const std::exception &)
              {
                row.status = "no summary";
              }
          }
        else
          row.status = rc == 3  ? std::string("unstable")
                       : rc < 0 ? "failed (signal " + std::to_string(-rc) +
                                    ": " + strsignal(-rc) + ")"
                                : "failed (exit " + std::to_string(rc) + ")";
        out << std::setprecision(3) << row.wall_s << " s, " << row.status
            << ", " << vertical << " error " << row.err_centre << " / "
            << row.err_outside
            << (row.status == "ok" ? "" : " (see " + dir + "/log.txt)")
            << std::endl;
        rows.push_back(row);
        write_tables(sweep, rows);
      }
    out << "Tables: " << base << ".csv, " << base << ".md\n";
    if (std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") != 0)
      out << "Plot skipped (python3-matplotlib not available).\n";
    else if (std::system(("/usr/bin/python3 " +
                          shell_quoted(std::string(ELASTOSPH_SOURCE_DIR) +
                                       "/scripts/plot_benchmark.py") +
                          " " + shell_quoted(base + ".csv") + " " +
                          shell_quoted(base + ".png") + " > /dev/null 2>&1")
                           .c_str()) == 0)
      out << "Plot: " << base << ".png\n";
    else
      out << "Plot skipped: scripts/plot_benchmark.py failed on " << base
          << ".csv.\n";
  }
} // namespace elastosph
