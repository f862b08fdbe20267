#ifndef elastosph_analysis_stability_analyzer_h
#define elastosph_analysis_stability_analyzer_h

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

namespace elastosph
{
  struct Scene;
  struct Material;

  /**
   * The Bloch symbol of a translation-invariant, lumped-mass operator on a
   * lattice: rho_t u_tt = sum over entries (L u)(x + offset) with dim x dim
   * blocks. A lattice has one node type (SPH, FEM Q1) or several (FEM Q2:
   * the 2^dim nodes of a 2 s cell). With the phase convention
   * u(x_node) = u_t exp(i k . x_node),
   *
   *   S(k)_{t t'} = sum_{entries (t, t')} block exp(i k . offset),
   *   A(k) = M^-1/2 S(k) M^-1/2,
   *
   * and the eigenvalues of -A(k) are omega^2 of the semi-discrete waves.
   * A plane wave of the continuum has the same amplitude on every node type,
   * which is how the acoustic branches are picked out of the Q2 spectrum.
   */
  template <int dim>
  struct LatticeSymbol
  {
    /// One block of the operator between node types.
    struct Entry
    {
      unsigned int                  row_type;
      unsigned int                  col_type;
      std::array<double, dim>       offset; ///< x_col - x_row
      std::array<double, dim * dim> block;  ///< row-major
    };

    std::string         name;
    double              spacing = 1; ///< node spacing s
    double              period  = 1; ///< lattice period (s, or 2 s for Q2)
    std::vector<double> mass;        ///< lumped mass per node type
    std::vector<Entry>  entries;
    /// For SPH: largest relative difference between the centre row and the
    /// rows of its lattice neighbours (0 for a translation-invariant row).
    double invariance_defect = 0;

    unsigned int
    n_types() const
    {
      return mass.size();
    }

    /**
     * omega^2 of every branch at @p k (eigenvalues of -A(k), ascending by
     * real part). @p max_imag receives the largest imaginary part (nonzero
     * only for a non-Hermitian symbol).
     */
    std::vector<double>
    frequencies_squared(const std::array<double, dim> &k,
                        double *max_imag = nullptr) const;

    /**
     * omega^2 of the acoustic branches at @p k: the dim branches whose
     * eigenvectors have the most weight on node-uniform amplitudes, the P
     * branch first (polarisation closest to k), then the shear branches
     * (ascending).
     */
    std::vector<double>
    acoustic_branches(const std::array<double, dim> &k) const;
  };

  /**
   * The interior row of the scene's SPH operator, read from the operator
   * assembled by SPHDiscretization and VeryWeakOperator on a free box large
   * enough that the centre row does not see the boundary (the box is
   * enlarged until the centre row equals its neighbours' rows). So the
   * symbol follows whichever scheme the scene selects.
   */
  template <int dim>
  LatticeSymbol<dim>
  sph_lattice_symbol(const Scene &scene);

  /**
   * The lumped Gauss-Lobatto FE_Q(@p degree)^dim stencil (degree 1 or 2,
   * Gauss-Lobatto quadrature of the stiffness as in the FEM solver) on the
   * node lattice of spacing @p node_spacing (cells of degree x spacing).
   */
  template <int dim>
  LatticeSymbol<dim>
  fem_lattice_symbol(const Material &material,
                     double          node_spacing,
                     unsigned int    degree);

  /// Extremes of a symbol over the Brillouin zone.
  template <int dim>
  struct ZoneScan
  {
    double                  max_eigenvalue = 0; ///< largest omega^2
    std::array<double, dim> k_max{};            ///< where
    double                  min_eigenvalue = 0; ///< smallest omega^2
    std::array<double, dim> k_min{};
    unsigned int            n_samples = 0; ///< wave vectors sampled
    /// (wave vector, branch) pairs of the samples whose omega^2 lies below
    /// -threshold * max_eigenvalue or is complex.
    unsigned int            growing_modes   = 0;
    double                  max_growth_rate = 0; ///< largest |Im omega|
    std::array<double, dim> k_growth{};          ///< where
    double                  threshold = 0;       ///< relative threshold
  };

  /**
   * Sample the zone [-pi / period, pi / period]^dim (by symmetry the half
   * with k_0 >= 0) at @p samples intervals per direction, then refine the
   * extremes by a pattern search.
   */
  template <int dim>
  ZoneScan<dim>
  scan_zone(const LatticeSymbol<dim> &symbol,
            unsigned int              samples,
            double                    relative_threshold = 1e-9);

  /// A row of stability.csv.
  struct StabilityRow
  {
    std::string  method;
    double       max_eigenvalue  = 0; ///< lambda_max of -A (omega_max^2)
    double       dt_max          = 0; ///< 2 / sqrt(max_eigenvalue)
    unsigned int growing_modes   = 0;
    double       max_growth_rate = 0; ///< largest real part of the modes
  };

  /// A row of dispersion.csv.
  struct DispersionRow
  {
    std::string method;
    std::string direction; ///< "100", "110", "111" (2D: "10", "11")
    std::string wave;      ///< "P", "S" (3D [110]: "S" and "S2")
    double      k;
    double      particles_per_wavelength;
    double      phase_velocity; ///< sqrt(omega^2) / k; negative if omega^2 < 0
    double      exact_velocity;
    double      rel_error;
  };

  /// Spectrum of the first-order system of a small box.
  struct BoxSpectrum
  {
    StabilityRow row;
    unsigned int n_dofs      = 0; ///< displacement unknowns
    unsigned int n_near_zero = 0; ///< eigenvalues of A with |.| < 1e-8 max
    unsigned int n_complex   = 0; ///< eigenvalues of A off the real axis
    double       smallest_magnitude = 0; ///< smallest |eigenvalue of A|
    double       threshold          = 0; ///< absolute growth-rate threshold
    /// Decided by the symmetric path: V A symmetric to 1e-12 (so n_complex
    /// is 0) with semidefinite dashpot blocks, whose energy argument makes
    /// the undamped eigenvalues decide growth.
    bool symmetric = false;
  };

  /// Energy growth of the real time stepping on a small box.
  struct BoxRun
  {
    std::string  case_name; ///< "free" or "scene"
    double       dt_fraction   = 0;
    double       dt            = 0;
    double       dt_bound      = 0; ///< the solver's bound 2 / sqrt(lambda)
    double       filter        = 0;
    unsigned int steps         = 0;
    double       growth_rate   = 0; ///< amplitude growth rate (per time)
    double       amplification = 0; ///< norm at the end / norm at start
    bool         stable        = true;
  };

  /// What the analyser does; the defaults are those of `--analyze`.
  struct StabilityOptions
  {
    unsigned int box_particles = 7; ///< particles per box edge
    /// Intervals per direction of the zone sampling (0: 16 in 3D, 64 in 2D).
    unsigned int zone_samples = 0;
    /// Lattice: omega^2 below -threshold * max counts as a growing mode.
    double lattice_threshold = 1e-9;
    /// Box: a real part above threshold * omega_max counts as growing (the
    /// sqrt of round-off at a zero eigenvalue is ~1e-8 omega_max).
    double box_threshold = 1e-6;
    /// Fractions of the solver's bound for the box time runs.
    std::vector<double> dt_fractions = {0.5, 0.95, 1.05};
    unsigned int        run_steps    = 4000;
    bool                box          = true; ///< the two box rows
    bool                runs         = true; ///< the box time runs
    /// Also power-iterate the scene's own operator (for the log).
    bool scene_operator = true;
    /// Random displacement of the non-boundary particles of the small box
    /// for box_spectrum (fraction of the spacing; > 0 overrides the scene's
    /// Geometry / Particle jitter, which the box spectra and runs use
    /// otherwise; the lattice symbol always uses the exact lattice).
    double jitter = 0;
  };

  /// Everything the analyser measured.
  struct StabilityReport
  {
    std::vector<StabilityRow>  stability;
    std::vector<DispersionRow> dispersion;
    std::vector<BoxRun>        runs;
  };

  /**
   * The small-box scene of the analysis: a box of @p n particles per edge
   * at the scene's spacing, h, kernel and corrections, no load and no
   * receivers; with @p scene_boundaries the kinds of the scene's boundary
   * ids 0 .. 2 dim - 1 on its faces (zero Dirichlet data), else all free.
   */
  Scene
  small_box_scene(const Scene &scene, unsigned int n, bool scene_boundaries);

  /**
   * All eigenvalues of [[0, I], [A, -D]] (A = L / rho on the free dofs, D
   * the dashpots / rho) of the operator of @p box (dense LAPACK). When V A
   * is symmetric (to 1e-12; V the volumes) and the dashpot blocks are
   * symmetric semidefinite, the eigenvalues of the symmetric
   * V^(1/2) A V^(-1/2) instead (Eigen): the energy then cannot grow unless
   * one of them is positive, damped or not, and n_complex is 0 by
   * construction. The small box of @p n particles per edge is enlarged to
   * the fewest spacings the summation-by-parts closures need.
   */
  template <int dim>
  BoxSpectrum
  box_spectrum(const Scene            &box,
               const std::string      &method,
               const StabilityOptions &options = StabilityOptions());

  /**
   * Run the real SPH stepping (SPHSolver::advance: dashpots, filter, fixed
   * particles) on @p box from a random displacement at @p dt_fraction of
   * @p bound (0: the solver's own bound, its power iteration) for @p steps
   * steps and measure the growth.
   */
  template <int dim>
  BoxRun
  box_run(const Scene       &box,
          const std::string &case_name,
          double             dt_fraction,
          unsigned int       steps,
          double             bound = 0);

  /// Dispersion rows of @p symbol along the lattice directions.
  template <int dim>
  std::vector<DispersionRow>
  dispersion_rows(const LatticeSymbol<dim>  &symbol,
                  const Material            &material,
                  const std::vector<double> &wavenumbers);

  /// The whole analysis of a scene (dim from the template argument).
  template <int dim>
  StabilityReport
  analyze_stability(const Scene            &scene,
                    const StabilityOptions &options,
                    std::ostream           &log);

  /**
   * Throws the InputError for a scene the analyser cannot analyse: with
   * Methods = fem (the FEM's lattice symbol alone) a Gmsh mesh or a degree
   * above 2. Checked before anything is computed or written.
   */
  void
  check_analyzable(const Scene &scene);

  /**
   * The `--analyze` entry point: analyse @p scene and write
   * <Directory>/analysis/stability.csv, dispersion.csv and (with SPH)
   * box_runs.csv; a summary goes to @p log. A scene without SPH gets the
   * lattice symbol of its FEM alone.
   */
  void
  analyze_scene(const Scene            &scene,
                std::ostream           &log,
                const StabilityOptions &options = StabilityOptions());
} // namespace elastosph

#endif
