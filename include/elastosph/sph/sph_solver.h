#ifndef elastosph_sph_sph_solver_h
#define elastosph_sph_sph_solver_h

#include <elastosph/boundary/damping_layer.h>
#include <elastosph/boundary/dashpots.h>
#include <elastosph/boundary/surface_load.h>
#include <elastosph/io/receiver_series.h>
#include <elastosph/io/surface_samples.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/very_weak_operator.h>
#include <elastosph/sph/weak_form_operator.h>

#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace elastosph
{
  struct Scene;
  template <int dim>
  class Domain;

  /**
   * Energy terms of level n (method.md: the balance E = W - D) as the
   * discrete invariant of the step (doc/theory.md, "The discrete energy
   * balance"): with a volume-symmetric operator kinetic + strain - load_work
   * + absorbed keeps its initial value to round-off, with either integrator
   * and with loads, dashpots, the damping layer and fixed particles.
   */
  struct EnergyRow
  {
    unsigned int step;
    double       time;
    /// 1/2 sum rho V v^{n-1/2} . v^{n+1/2}
    double kinetic;
    /// -1/2 sum V u . L u (minus dt^2 / (24 rho) sum V |L u|^2 with the
    /// fourth-order integrator), plus the damping layer's face springs
    double strain;
    /// work of the loads and of the reactions of prescribed motion
    double load_work;
    /// energy taken out by dashpots, the layer and the stabilization
    double absorbed;
    /// 1/2 sum rho V |v^n|^2 - 1/2 sum V u . L u (+ springs): the energy at
    /// t_n itself, >= 0 for a symmetric L whatever the step, which the
    /// invariant is not beyond the stability bound; the instability check
    /// and growth rates use it
    double level_energy;
  };

  /// A kernel interpolation to one receiver, with its actual support.
  struct ReceiverStencil
  {
    std::vector<std::pair<unsigned int, double>> raw;   ///< (particle, weight)
    std::vector<std::pair<unsigned int, double>> sharp; ///< after eq. (35)
    unsigned int                                 n_particles = 0;
    double weight_sum = 0; ///< sum W V before normalisation
    double nearest    = 0; ///< distance to the nearest particle
  };

  /**
   * The SPH solver: set-up (particles, quadrature data, the scheme's
   * operator: very-weak form or matrix-free weak form, boundary terms,
   * step size) and explicit central differences in the leapfrog form
   *
   *   v^{n+1/2} = v^{n-1/2} + dt (L u^n + F^n - D_a v^n) / rho,
   *   v^n = (v^{n+1/2} + v^{n-1/2}) / 2 (implicit only in the row's own
   *   dim x dim dashpot block), u^{n+1} = u^n + dt v^{n+1/2},
   *
   * where D_a holds the dashpots and rho d(x_a) I of the damping layer
   * (boundary/damping_layer.h), a scalar row for a layer particle off the
   * transmitting faces; in the layer the dashpot rows also carry the
   * explicit spring force -d/2 D_a^LK u^n.   *
   * which is eq. (23)/(32) written with half-step velocities. Fixed
   * particles take u = g(x, t) (eq. 30). The conservative smoothing (eq. 33)
   * acts on v^{n+1/2} (or u^{n+1}) after each step when its coefficient is
   * not zero; deconvolution (eq. 35) only on outputs.
   */
  template <int dim>
  class SPHSolver
  {
  public:
    SPHSolver(const Scene &scene, const Domain<dim> &domain);
    ~SPHSolver();

    /// Run the scene to its end time, writing outputs under
    /// <Directory>/sph/. Throws InstabilityError on blow-up. The solver
    /// then stands at End time: displacement(), velocity() and
    /// current_time() are u^N, v^N and t_N.
    void
    run(std::ostream &log);

    /// Receiver series of the last run(): raw or after deconvolution.
    ReceiverSeries<dim>
    traces(bool sharpened) const;

    /// u_z of the free-surface particles at `Receivers/Surface times`.
    const SurfaceSamples<dim> &
    surface_samples() const
    {
      return surface;
    }

    /// Key figures of the last run() (the content of sph/summary.json).
    const std::vector<std::pair<std::string, double>> &
    summary() const
    {
      return summary_values;
    }

    const SPHDiscretization<dim> &
    discretization() const
    {
      return *disc;
    }
    const SPHOperator<dim> &
    spatial_operator() const
    {
      return *op;
    }
    /// Largest eigenvalue of -L / rho (stable_step_eigenvalue()) plus the
    /// damping-layer springs.
    double
    largest_eigenvalue() const
    {
      return lambda_max;
    }
    /// The integrator's stable step: 2 / sqrt(largest_eigenvalue())
    /// (leapfrog), 2 sqrt(3) / sqrt(largest_eigenvalue()) (fourth order,
    /// without damping-layer springs; with them the bound of
    /// time_step_bound()'s comment); with the Stabilization's largest
    /// damping rate mu > 0, 4 / (mu + sqrt(mu^2 + 4 omega^2)) for both
    /// (omega^2 = largest_eigenvalue()).
    double
    time_step_bound() const;
    double
    time_step() const
    {
      return dt;
    }
    /// Why an automatic step sits below the safety factor's share of the
    /// bound: " (the step follows the load's pulse: ...)", else empty.
    std::string
    time_step_note() const;

    /// Set u^0 and v^{-1/2} (interleaved, dim per real particle); the fixed
    /// rows keep their prescribed start (g(0) and its backward difference).
    void
    set_state(const std::vector<double> &u, const std::vector<double> &v);
    /**
     * Advance one step from t^n to t^{n+1}. With @p with_energy the energy
     * terms of level n are computed (energy() returns them afterwards).
     */
    void
    advance(bool with_energy = false);

    /**
     * As advance(), calling @p at_level_n once u^n and v^n are both known
     * (before u moves on): receivers and snapshots sample there.
     */
    void
    advance(bool with_energy, const std::function<void()> &at_level_n);
    double
    current_time() const
    {
      return time;
    }
    const std::vector<double> &
    displacement() const
    {
      return u;
    }
    /// Velocity at the current integer time level (v^n).
    const std::vector<double> &
    velocity() const
    {
      return v_now;
    }
    /// Energy terms of the level before the last advance(true).
    const EnergyRow &
    energy() const
    {
      return last_energy;
    }

    /// Stencil of receiver @p r of the scene.
    const ReceiverStencil &
    receiver_stencil(unsigned int r) const
    {
      return stencils[r];
    }

    /// One deconvolution step (eq. 35) of an interleaved particle field.
    std::vector<double>
    deconvolve(const std::vector<double> &field) const;

  private:
    // advance() with @p move_on; without it the step stops after
    // @p at_level_n, leaving u^n, v^n and t_n (run()'s last level).
    void
    step(bool                         with_energy,
         const std::function<void()> &at_level_n,
         bool                         move_on);
    // u^0 = g(0) and v^{-1/2} = (g(0) - g(-dt)) / dt on the fixed rows.
    void
    impose_fixed_start();
    void
    compute_forces(double t);
    /// Lf = L f + rho F_tt, so that the fourth-order integrator's force is
    /// f + dt^2 / (12 rho) Lf (added in advance()'s update).
    void
    correct_force(const std::vector<double> &f);
    void
                                apply_filter(std::vector<double> &field) const;
    mutable std::vector<double> filter_scratch;
    /// beta (c_p / h) rho R v (Stabilization > 0).
    void
                        compute_stabilization();
    std::vector<double> stab_force;
    void
    check_stability(const EnergyRow &e) const;

    const Scene                            &scene;
    std::unique_ptr<SPHDiscretization<dim>> disc;
    std::unique_ptr<SPHOperator<dim>>       op;
    std::unique_ptr<SurfaceLoad<dim>>       load;
    std::vector<unsigned int>               loaded; ///< its rows' particles
    /// Dashpot rows, with rho d I of the damping layer added, and their
    /// (rho/dt I + D/2)^-1.
    std::vector<typename Dashpots<dim>::Row> damped_rows;
    std::vector<dealii::Tensor<2, dim>>      damped_inverse;
    /// The layer's spring d/2 D_LK of each damped row (empty without a
    /// layer).
    std::vector<dealii::Tensor<2, dim>> damped_spring;
    /// The other particles in the damping layer, with g = d dt / 2.
    std::vector<unsigned int> layer_particles;
    std::vector<double>       layer_g;
    std::vector<unsigned int> fixed;
    /// g(t_{n+1}) and (g(t_{n+1}) - g(t_n)) / dt of each fixed particle and
    /// component, for the step under way.
    std::vector<double> fixed_next, fixed_velocity;
    /// g(x, t) component d on the fixed particles.
    std::function<double(const dealii::Point<dim> &, unsigned int, double)>
                                 fixed_displacement;
    std::vector<ReceiverStencil> stencils;
    // The kernel neighbours of each particle (compressed rows: the
    // operator's pattern, or a neighbour list where that pattern is not the
    // kernel's support) and W_ab V_b (b != a, real) on them, for eq. 33/35.
    std::vector<unsigned int> smooth_start, smooth_col;
    std::vector<double>       smoothing_weight;

    double setup_seconds = 0;
    double lambda_max    = 0;
    // The damping-layer springs' share of lambda_max (explicit, outside the
    // fourth-order step's modified operator).
    double spring_eigenvalue = 0;
    // The automatic step is the load pulse's cap, not the stability bound's.
    bool step_follows_pulse = false;
    // The automatic step's cap: at most Pulse duration / steps_per_pulse.
    unsigned int steps_per_pulse = 4;
    // Upper bound of the Stabilization's damping rate (1/time), 0 without.
    double         damping_rate = 0;
    StepEigenvalue step_eigenvalue;
    double         dt               = 0;
    double         time             = 0;
    unsigned int   step_number      = 0;
    double         reference_energy = 0;

    std::vector<double> u, v_half, v_now, v_new, force, Lu;
    // Fourth-order integrator: f with the fixed rows' rho g_tt (only with
    // fixed particles), L f and the loads at t -+ dt for d^2F/dt^2.
    bool                fourth_order = false;
    std::vector<double> corrected, Lf, load_before, load_after;
    // f at the two previous levels, for v^n to fourth order.
    std::vector<double> f_prev, f_prev2;
    double              load_work = 0, absorbed = 0;
    /// load_work with the half step after t_n of the loads and reactions
    /// (without the fourth-order step's L P part), for the check's scale.
    double work_ahead = 0;
    /// The rows that carry work (loaded and fixed particles, sorted), with
    /// each one's index in `fixed` (-1: loaded only), and per row and
    /// component at the previous level: its part of the external force, P =
    /// L's input minus L u (the load; rho g_tt - L u on fixed rows) and L u.
    std::vector<unsigned int> work_rows;
    std::vector<int>          work_fixed;
    std::vector<double>       work_force_prev, work_p_prev, work_Lu_prev;
    EnergyRow                 last_energy{};
    // Receiver samples: per sample time, per receiver, u and v (raw and
    // sharpened), dim values each.
    std::vector<double>                         sample_times;
    std::vector<double>                         samples_raw, samples_sharp;
    std::vector<EnergyRow>                      energy_rows;
    std::vector<std::pair<std::string, double>> summary_values;

    void
    record_receivers();
    void
                              record_surface();
    SurfaceSamples<dim>       surface;
    std::vector<unsigned int> surface_particles;
  };
} // namespace elastosph

#endif
