// The elastosph program: runs, checks or documents a scene file.
#include <elastosph/analysis/benchmark_driver.h>
#include <elastosph/analysis/stability_analyzer.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/stop_signal.h>
#include <elastosph/scene/scene.h>
#include <elastosph/scene/simulation.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

namespace
{
  const char *usage =
    "Usage: elastosph [options] SCENE.prm\n"
    "  SCENE.prm            run the scene ('-' reads it from standard input,\n"
    "                       so scripts can append 'set' lines)\n"
    "  --validate SCENE     check the scene, report the set-up, exit\n"
    "  --analyze SCENE      dispersion and stability analysis of the scene's\n"
    "                       discretisation, written to <Directory>/analysis/\n"
    "  --benchmark SWEEP    run every configuration of a sweep file and\n"
    "                       write the run-time/error table and plot\n"
    "                       (doc/benchmarks.md, prm/benchmarks/; '-'\n"
    "                       reads it from standard input)\n"
    "  --print-parameters   print every parameter with its default and\n"
    "                       documentation in .prm form\n"
    "  --print-benchmark-parameters\n"
    "                       the same for a sweep file's Benchmark section\n"
    "  --version            program, deal.II and build options\n"
    "  --help               this text\n"
    "Exit status: 0 done, 1 bad scene or sweep, 2 bad command line, 3 the\n"
    "run went unstable, 4 any other failure, 128 + N stopped by signal N\n"
    "in the time loop (Ctrl-C: 130; the run's results are removed, the\n"
    "earlier ones put back; a second Ctrl-C ends it at once; before the\n"
    "loop the signal ends the set-up, after it the run completes).\n";

  // Started by an MPI launcher (Open MPI, MPICH's hydra, PMIx)?
  bool
  launched_by_mpi()
  {
    for (const char *variable :
         {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
      if (std::getenv(variable) != nullptr)
        return true;
    return false;
  }
} // namespace

int
main(int argc, char **argv)
{
  // MPI only where a run needs it: under a launcher, or for a scene with
  // the FEM solver (started below, once the scene is read). Without a
  // launcher Open MPI's singleton start-up forks its daemon, about 0.4 s,
  // as long as a small SPH run; the printing options, the benchmark driver
  // (its runs are child processes) and SPH-only scenes do without it.
  std::optional<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  const auto                                              start_mpi = [&]() {
    if (!mpi)
      mpi.emplace(argc, argv, 1);
  };
  if (launched_by_mpi())
    start_mpi();
  else
    dealii::MultithreadInfo::set_thread_limit(1);
  const bool root = elastosph::first_rank();
  // Progress reaches a log file as it is printed, not 4 KiB at a time (the
  // standard output is fully buffered when redirected).
  std::cout << std::unitbuf;

  std::string scene_file;
  bool        validate = false;
  bool        analyze  = false;
  bool        sweep    = false;
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--help" || arg == "-h")
        {
          if (root)
            std::cout << usage;
          return 0;
        }
      else if (arg == "--version")
        {
          if (root)
            std::cout << "ElastoSPH " << ELASTOSPH_VERSION << " (deal.II "
                      << DEAL_II_PACKAGE_VERSION << ", "
                      << (ELASTOSPH_NATIVE_BUILD ? "-march=native" : "portable")
                      << " build)\n";
          return 0;
        }
      else if (arg == "--print-parameters")
        {
          if (root)
            elastosph::print_parameters(std::cout);
          return 0;
        }
      else if (arg == "--print-benchmark-parameters")
        {
          if (root)
            elastosph::print_benchmark_parameters(std::cout);
          return 0;
        }
      else if (arg == "--validate")
        validate = true;
      else if (arg == "--analyze")
        analyze = true;
      else if (arg == "--benchmark")
        sweep = true;
      else if (arg.size() > 1 && arg[0] == '-' && arg != "-")
        {
          if (root)
            std::cerr << "elastosph: unknown option '" << arg << "'.\n"
                      << usage;
          return 2;
        }
      else if (scene_file.empty())
        scene_file = arg;
      else
        {
          if (root)
            std::cerr << "elastosph: more than one scene file given ('"
                      << scene_file << "', '" << arg << "').\n";
          return 2;
        }
    }
  if (scene_file.empty())
    {
      if (root)
        std::cerr << "elastosph: no scene file given.\n" << usage;
      return 2;
    }
  if (int(validate) + int(analyze) + int(sweep) > 1)
    {
      if (root)
        std::cerr << "elastosph: --validate, --analyze and --benchmark "
                     "exclude each other; give one.\n"
                  << usage;
      return 2;
    }

  if (sweep)
    {
      // The runs are child processes, each with its own MPI start-up.
      if (!root)
        return 0;
      try
        {
          elastosph::run_benchmark(
            scene_file,
            std::filesystem::read_symlink("/proc/self/exe").string(),
            std::cout);
        }
      catch (const elastosph::InputError &e)
        {
          std::cerr << "elastosph: " << e.what() << "\n";
          return 1;
        }
      catch (const std::exception &e)
        {
          std::cerr << "elastosph: error: " << e.what() << "\n";
          return 4;
        }
      return 0;
    }

  try
    {
      // Rank 0 reads and parses first, so a bad scene gives one message, not
      // N; the others parse the text it read (only rank 0 has the standard
      // input under mpirun).
      int               ok = 1;
      std::string       text;
      elastosph::Scene  scene;
      const std::string name = elastosph::scene_display_name(scene_file);
      if (root)
        {
          try
            {
              text  = elastosph::read_scene_text(scene_file);
              scene = elastosph::read_scene_from_string(text, name);
            }
          catch (const elastosph::InputError &e)
            {
              std::cerr << "elastosph: " << e.what() << "\n";
              ok = 0;
            }
        }
      if (mpi)
        ok = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, ok, 0);
      if (!ok)
        return 1;
      if (mpi)
        text = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, text, 0);
      if (!root)
        scene = elastosph::read_scene_from_string(text, name);
      if (scene.run_fem)
        start_mpi();
      if (validate)
        {
          // Every rank sets up the FEM; one reports it (the others' copies
          // went to stderr, interleaved mid-line with it).
          std::ostringstream other_rank;
          elastosph::validate_scene(scene,
                                    root
                                      ? static_cast<std::ostream &>(std::cout)
                                      : other_rank,
                                    false,
                                    true);
          if (root)
            std::cout << "Scene is valid.\n";
        }
      else if (analyze)
        {
          if (root)
            {
              // The scene as a run would check it (but the stability guard:
              // the analyser is there to analyse what it refuses), with
              // its messages, before anything is computed or written.
              const elastosph::Scene validated =
                elastosph::validate_scene(scene, std::cout, true);
              // Before the analysis (minutes on a large box), not after it.
              elastosph::check_analyzable(validated);
              elastosph::require_writable_directory(scene,
                                                    scene.output.directory +
                                                      "/analysis",
                                                    true);
              // As a run (on a Gmsh mesh at the particles' spacing, not
              // the requested one).
              elastosph::analyze_scene(validated, std::cout);
            }
        }
      else
        {
          elastosph::catch_stop_signals();
          elastosph::run_scene(scene, std::cout);
        }
    }
  catch (const elastosph::InputError &e)
    {
      if (root)
        std::cerr << "elastosph: " << e.what() << "\n";
      return 1;
    }
  catch (const elastosph::InstabilityError &e)
    {
      // Found by a collective check (FEM) or on the first rank (SPH): the
      // first rank reports it once.
      if (root)
        std::cerr << "elastosph: the run went unstable: " << e.what() << "\n";
      return 3;
    }
  catch (const elastosph::InterruptedError &e)
    {
      if (root)
        std::cerr << "elastosph: " << e.what() << "\n";
      return 128 + e.signal;
    }
  catch (const std::exception &e)
    {
      // Possibly one rank's own failure: each rank says which it is.
      const bool parallel =
        dealii::Utilities::MPI::job_supports_mpi() &&
        dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1;
      std::cerr << "elastosph: error"
                << (parallel ? " (rank " +
                                 std::to_string(
                                   dealii::Utilities::MPI::this_mpi_process(
                                     MPI_COMM_WORLD)) +
                                 ")"
                             : std::string())
                << ": " << e.what() << "\n";
      return 4;
    }
  return 0;
}
