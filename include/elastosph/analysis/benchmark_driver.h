#ifndef elastosph_analysis_benchmark_driver_h
#define elastosph_analysis_benchmark_driver_h

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /**
   * One configuration of a sweep: a method, a variant and the scene
   * overrides that make it ("Section/Entry = value" each).
   */
  struct BenchmarkConfiguration
  {
    std::string                                      method;  ///< sph, fem
    std::string                                      variant; ///< paper, q2..
    double                                           resolution     = 0;
    double                                           h_over_spacing = 0;
    unsigned int                                     degree         = 0;
    std::vector<std::pair<std::string, std::string>> overrides;

    /// A file-name-safe identifier, e.g. "sph_paper_0.25".
    std::string
    id() const;
    /// The overrides as .prm text to append to the base scene.
    std::string
    prm_lines() const;
  };

  /**
   * The `Benchmark` section of a sweep file (`elastosph --benchmark
   * SWEEP.prm`, doc/benchmarks.md): a base scene and the families of
   * configurations to run on it.
   */
  struct BenchmarkParameters
  {
    std::string scene_file;
    std::string name;
    std::string directory;
    std::string work_directory;
    bool        quick          = false;
    double      quick_end_time = 0;
    /// Wall-clock limit of each run in seconds (0: none); a run past it is
    /// stopped and its row marked "timed out".
    double                                           run_time_limit = 0;
    std::vector<std::pair<std::string, std::string>> overrides;
    /// Receivers/Points of every configuration ('x, y, z; ...'); empty: the
    /// base scene's.
    std::string receivers;
    /// (scheme, spacings) of the SPH series.
    std::vector<std::pair<std::string, std::vector<double>>> sph_runs;
    /// (degree, cell sizes) of the FEM series.
    std::vector<std::pair<unsigned int, std::vector<double>>> fem_runs;
    double                                                    ablation_spacing;
    std::vector<std::string>                                  ablations;
    /// MPI ranks of every FEM run as given (0: as many as the SPH runs'
    /// OpenMP threads), and the count the runs use (fem_ranks()).
    unsigned int fem_ranks_entry = 0;
    /// mpirun (else mpiexec) as found on the PATH when the sweep was read;
    /// empty if neither is there.
    std::string launcher;
    /// The OpenMP threads of the SPH runs (the children inherit the
    /// environment: OMP_NUM_THREADS, else the cores).
    static unsigned int
    sph_threads();
    /// MPI ranks of the FEM runs: the entry, or for 0 sph_threads() (one
    /// rank without a launcher).
    unsigned int
    fem_ranks() const;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Reads and checks the section; @p sweep_file ("-": standard input,
    /// paths relative to the working directory) resolves relative paths,
    /// @p text is its content (for the messages' line numbers).
    void
    parse_parameters(dealii::ParameterHandler &prm,
                     const std::string        &sweep_file,
                     const std::string        &text);

    /// Every configuration of the sweep, in the order they run.
    std::vector<BenchmarkConfiguration>
    configurations() const;
  };

  /// Every ablation the `Ablations` entry accepts, with its overrides.
  const std::vector<
    std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> &
  benchmark_ablations();

  /// The `Benchmark` section's entries with defaults and documentation, in
  /// .prm form (`elastosph --print-benchmark-parameters`).
  void
  print_benchmark_parameters(std::ostream &out);

  /**
   * Read @p sweep_file ("-": standard input) and check every configuration's
   * scene (the scene parser and validate_scene). Throws InputError naming the
   * file and, for a bad configuration, its id.
   */
  BenchmarkParameters
  read_sweep(const std::string &sweep_file);

  /**
   * Read @p sweep_file, check every configuration's scene, run each one as
   * a child process of @p program (this executable) and write
   * <Directory>/<Name>.csv, .md and .png. Throws InputError for a bad sweep
   * before anything runs.
   */
  void
  run_benchmark(const std::string &sweep_file,
                const std::string &program,
                std::ostream      &out);
} // namespace elastosph

#endif
