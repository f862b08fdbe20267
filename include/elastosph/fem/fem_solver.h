#ifndef elastosph_fem_fem_solver_h
#define elastosph_fem_fem_solver_h

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace elastosph
{
  struct Scene;
  template <int dim>
  class Domain;
  template <int dim>
  class ReceiverSeries;
  template <int dim>
  struct SurfaceSamples;
  class EnergySeries;

  /**
   * Cells per side of the FEM box mesh: `FEM/Cell size`, or the particle
   * spacing when it is 0. Throws InputError naming the entry in use when it
   * does not divide the box. Used by the solver and by the scene checks.
   */
  template <int dim>
  std::vector<unsigned int>
  fem_box_subdivisions(const Scene &scene, const Domain<dim> &domain);

  /// How the stiffness operator K u is applied (see doc/fem.md).
  enum class FEMOperatorKind
  {
    /// deal.II MatrixFree / FEEvaluation, sum factorisation (the default).
    matrix_free,
    /// An assembled Trilinos sparse matrix (kept for the comparison).
    assembled
  };

  /// Switches that the scene file does not carry (tests, benchmarks).
  struct FEMOptions
  {
    FEMOperatorKind operator_kind = FEMOperatorKind::matrix_free;
    /// Write <Output Directory>/fem/ (receivers, energy, snapshots).
    bool write_output = true;
    /// Lanczos steps for the largest eigenvalue of M^-1 K.
    unsigned int lanczos_steps = 40;
  };

  /// What a FEM run did, for the log and summary.json.
  struct FEMSummary
  {
    unsigned int  degree    = 0;
    unsigned long n_dofs    = 0;
    unsigned long n_cells   = 0;
    unsigned int  n_ranks   = 1;
    double        cell_size = 0;        ///< largest cell edge
    std::string   operator_name;        ///< "matrix-free" or "assembled"
    double        lambda_max       = 0; ///< estimate of lambda_max(M^-1 K)
    double        stability_bound  = 0; ///< 2 / sqrt(lambda_max)
    double        time_step        = 0;
    unsigned long n_steps          = 0;
    double        final_time       = 0;
    double        setup_seconds    = 0; ///< mesh, DoFs, operator, dt
    double        stepping_seconds = 0; ///< the time loop without output
    double        output_seconds   = 0; ///< receivers, energy, snapshots
    double        operator_seconds = 0; ///< the K u applications alone
    /// DoF updates per second of the whole step (n_dofs n_steps / stepping).
    double dof_steps_per_second = 0;

    /// (key, value) pairs, numbers as text, for summary.json.
    std::vector<std::pair<std::string, std::string>>
    entries() const;

    /// A few readable lines.
    void
    print(std::ostream &out) const;
  };

  /**
   * The finite-element reference solver: vector elasticity with FE_Q(p)^dim
   * on Gauss-Lobatto nodes and Gauss-Lobatto quadrature (spectral elements:
   * diagonal mass), explicit central differences (leap-frog with half-step
   * velocities), on a parallel::distributed::Triangulation.
   *
   * Boundaries by id, as in the scene: free (nothing), Dirichlet (Fixed
   * displacement, imposed nodally), Lysmer-Kuhlemeyer dashpots on the
   * transmitting ids (a lumped damping block per boundary node, treated
   * implicitly in the velocity; the damping layer of
   * boundary/damping_layer.h adds M d(x) I to the block of every node in
   * it), the surface load (the Lamb patch,
   * integrated exactly on axis-aligned faces; a point force for Half width
   * 0) and general tractions (muparser). See doc/fem.md.
   *
   * The constructor builds everything and chooses the time step; run()
   * steps to the end time and writes <Output Directory>/fem/. Collective:
   * every rank of MPI_COMM_WORLD calls every member.
   */
  template <int dim>
  class FEMSolver
  {
  public:
    /// A field given by (point, component) -> value.
    using Field =
      std::function<double(const dealii::Point<dim> &, unsigned int)>;

    /**
     * Set up mesh, DoFs, operator, mass, boundary terms, receivers and the
     * time step. Throws InputError (e.g. a Cell size that does not divide
     * the box, or a Time step above the stability bound).
     */
    FEMSolver(const Scene       &scene,
              const Domain<dim> &domain,
              const FEMOptions  &options = FEMOptions());
    ~FEMSolver();

    /**
     * Start from displacement @p displacement and velocity @p velocity
     * (interpolated at the nodes) instead of rest. Call before run().
     */
    void
    set_initial_condition(const Field &displacement, const Field &velocity);

    /**
     * Step from t = 0 to the end time, record receivers and energy, write
     * the outputs, print progress and the summary to @p log (rank 0).
     * Throws InstabilityError when the energy becomes NaN or grows beyond
     * 1000 times the energy put in.
     */
    void
    run(std::ostream &log);

    /// The receiver traces (complete on every rank after run()).
    const ReceiverSeries<dim> &
    receivers() const;

    /// u_z of the free-surface nodes at `Receivers/Surface times` (all
    /// nodes on rank 0 after run()).
    const SurfaceSamples<dim> &
    surface_samples() const;

    /// The energy rows (complete on every rank after run()).
    const EnergySeries &
    energies() const;

    /// Sizes, time step and timings.
    const FEMSummary &
    summary() const;

    /// The time step in use.
    double
    time_step() const;

    /// Time of the current displacement (end of run(): n_steps dt).
    double
    current_time() const;

    /**
     * L2 norm over the domain of (u_h - @p exact) at the current time,
     * with a Gauss rule of p + 2 points per direction.
     */
    double
    displacement_l2_error(const Field &exact) const;

    /**
     * Sum over all nodes of the load vector at time @p t (surface load and
     * tractions): the total force on the body (exact integration check).
     */
    dealii::Tensor<1, dim>
    total_load(double t) const;

    /**
     * One application of the stiffness operator, K u to the current
     * displacement (zero before run()), the product every time step
     * computes, without boundary terms or the update. For benchmarks
     * (tests/benchmarks/bench_fem.cc); changes no state that run() uses.
     */
    void
    apply_operator();

    /// Bytes of the stiffness operator's stored data: the sparse matrix, or
    /// MatrixFree's DoF index and mapping data.
    std::size_t
    operator_memory() const;

  private:
    class Impl;
    std::unique_ptr<Impl> impl;
  };
} // namespace elastosph

#endif
