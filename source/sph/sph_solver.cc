#include <elastosph/base/before_start.h>
#include <elastosph/base/exceptions.h>
#include <elastosph/base/huge_pages.h>
#include <elastosph/base/stop_signal.h>
#include <elastosph/base/text.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/io/energy_series.h>
#include <elastosph/io/particle_output.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/sph_solver.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/timer.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace elastosph
{
  namespace
  {
    // Moving least squares of total degree @p q at @p x over the first @p n
    // particles of @p pos within (q + 1) spacings @p s, with weights
    // (1 - r^2 / rho^2)^4: phi_b = w_b p(x_b - x) . c with M c = p(0), M =
    // sum_b w_b p p^T over the monomials, exact for polynomial fields of
    // degree q, where a Shepard average is exact for constants only (on the
    // 2D Lamb scene at spacing 0.125 a receiver between particles read v_y
    // 8x less accurately than one on a particle). q + 1 spacings: below a
    // free surface the stencil needs q + 1 layers of particles. False (and
    // @p result untouched) where the stencil is singular.
    template <int dim>
    bool
    moving_least_squares(const dealii::Point<dim>                     &x,
                         const std::vector<dealii::Point<dim>>        &pos,
                         const unsigned int                            n,
                         const double                                  s,
                         const unsigned int                            q,
                         std::vector<std::pair<unsigned int, double>> &result)
    {
      const double                                 rho = (q + 1) * s;
      std::vector<std::pair<unsigned int, double>> w;
      for (unsigned int b = 0; b < n; ++b)
        {
          const double r2 = x.distance_square(pos[b]) / (rho * rho);
          if (r2 < 1)
            w.emplace_back(b, std::pow(1 - r2, 4));
        }
      // The exponents of the monomials of degree <= q.
      std::vector<std::array<unsigned int, dim>>            exponents;
      std::array<unsigned int, dim>                         e{};
      const std::function<void(unsigned int, unsigned int)> add =
        [&](const unsigned int d, const unsigned int left) {
          if (d == dim)
            {
              exponents.push_back(e);
              return;
            }
          for (unsigned int k = 0; k <= left; ++k)
            {
              e[d] = k;
              add(d + 1, left - k);
            }
        };
      add(0, q);
      const unsigned int m     = exponents.size();
      const auto         basis = [&](const dealii::Point<dim> &y) {
        Eigen::VectorXd p(m);
        for (unsigned int k = 0; k < m; ++k)
          {
            p[k] = 1;
            for (unsigned int d = 0; d < dim; ++d)
              p[k] *= std::pow((y[d] - x[d]) / s, exponents[k][d]);
          }
        return p;
      };
      if (w.size() < m)
        return false;
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
      for (const auto &b : w)
        {
          const Eigen::VectorXd p = basis(pos[b.first]);
          M += b.second * p * p.transpose();
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
      const auto &lambda = eig.eigenvalues();
      if (!(lambda[0] > 1e-10 * lambda[m - 1]))
        return false;
      // p(0) is the first unit vector (the constant comes first).
      const Eigen::VectorXd c =
        eig.eigenvectors() *
        eig.eigenvectors().row(0).transpose().cwiseQuotient(lambda);
      for (auto &b : w)
        b.second *= basis(pos[b.first]).dot(c);
      result = std::move(w);
      return true;
    }
  } // namespace

  namespace
  {
    // The velocity at t = 0 that receivers and snapshots report: the
    // initial condition, v^{-1/2} of the start (the mean of the half steps
    // is off it by O(dt) under a load with a kink at t = 0, the triangle
    // pulse), but on prescribed rows, whose v^{-1/2} is the backward
    // difference of g, the central one, v_now.
    std::vector<double>
    start_velocity(const std::vector<double>       &v_half,
                   const std::vector<double>       &v_now,
                   const std::vector<unsigned int> &fixed,
                   const unsigned int               dim)
    {
      std::vector<double> v = v_half;
      for (const unsigned int a : fixed)
        for (unsigned int d = 0; d < dim; ++d)
          v[std::size_t(a) * dim + d] = v_now[std::size_t(a) * dim + d];
      return v;
    }
  } // namespace

  template <int dim>
  SPHSolver<dim>::SPHSolver(const Scene &scene, const Domain<dim> &domain)
    : scene(scene)
  {
    const auto setup_start = std::chrono::steady_clock::now();
    disc                   = std::make_unique<SPHDiscretization<dim>>(scene,
                                                    domain,
                                                    generate_particles(scene,
                                                                       domain));
    // The operator does not know the scene: its refusals (a singular moment
    // matrix of the consistent scheme) get the entry that cures them.
    try
      {
        op = create_sph_operator(*disc, scene.material);
      }
    catch (const InputError &e)
      {
        scene.fail("SPH", "Smoothing length", e.what());
      }
    load   = std::make_unique<SurfaceLoad<dim>>(scene, *disc);
    loaded = load->loaded_particles();

    const unsigned int n   = disc->n_particles();
    const auto        &ps  = disc->particles();
    const double       rho = scene.material.density;
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int p = ps.patch_start[a]; p < ps.patch_start[a + 1]; ++p)
        if (scene.boundary.kind(ps.patches[p].boundary_id) ==
            BoundaryKind::fixed)
          {
            fixed.push_back(a);
            break;
          }
    // Each particle's index in `fixed`, -1 for the others: what the
    // dashpots, the layer and the work rows below leave out or mark.
    std::vector<int> fixed_index(n, -1);
    for (std::size_t k = 0; k < fixed.size(); ++k)
      fixed_index[fixed[k]] = int(k);

    if (!fixed.empty())
      {
        // One parser per solver (deal.II's FunctionParser is not shared).
        auto g = std::make_shared<dealii::FunctionParser<dim>>(dim);
        g->initialize(dim == 2 ? "x,y,t" : "x,y,z,t",
                      split_list(scene.boundary.fixed_displacement, ';'),
                      expression_constants(),
                      true);
        fixed_displacement = [g](const dealii::Point<dim> &x,
                                 const unsigned int        d,
                                 const double              t) {
          return continued_before_start(
            [&](const double time) {
              g->set_time(time);
              return g->value(x, d);
            },
            t);
        };
      }

    // Damped rows: the dashpots plus rho d(x_a) I of the damping layer,
    // each solved with (rho/dt I + D/2)^-1. Layer particles without a
    // dashpot get a scalar row; without a layer both lists stay as the
    // dashpots alone, so Damping layer width = 0 costs nothing per step.
    // In the layer the dashpot rows also get the spring S_a = d/2 D_a:
    // sigma = -rho C (v + d/2 u) is the outgoing condition of the damped
    // medium to first order in d (the bare dashpot only for d = 0).
    damped_rows = Dashpots<dim>(scene, *disc).rows();
    // A particle on a fixed face is Dirichlet whatever else it touches: no
    // dashpot (it would only add a dissipation that does not act).
    damped_rows.erase(std::remove_if(damped_rows.begin(),
                                     damped_rows.end(),
                                     [&](const auto &row) {
                                       return fixed_index[row.a] >= 0;
                                     }),
                      damped_rows.end());
    double                  spring_bound = 0;
    const DampingLayer<dim> layer(scene, domain);
    if (layer.active())
      {
        // Fixed particles follow g(x, t): no layer row for them.
        std::vector<bool> has_row(n, false);
        for (unsigned int a = 0; a < n; ++a)
          has_row[a] = fixed_index[a] >= 0;
        for (auto &row : damped_rows)
          {
            has_row[row.a] = true;
            const double d = layer.coefficient(ps.position[row.a]);
            damped_spring.push_back((0.5 * d) * row.D);
            // lambda_max(S_a), S_a symmetric (the Frobenius norm it took
            // before is up to sqrt(dim) larger: 1.29x on a face).
            spring_bound = std::max(spring_bound,
                                    dealii::eigenvalues(dealii::symmetrize(
                                      damped_spring.back()))[0] /
                                      rho);
            for (unsigned int i = 0; i < dim; ++i)
              row.D[i][i] += rho * d;
          }
        for (unsigned int a = 0; a < n; ++a)
          if (!has_row[a])
            if (const double d = layer.coefficient(ps.position[a]); d > 0)
              {
                layer_particles.push_back(a);
                layer_g.push_back(d); // times dt / 2 once dt is known
              }
      }

    // The integrator: fourth order for the symmetric default scheme.
    fourth_order = scene.time.integrator == Integrator::fourth_order ||
                   (scene.time.integrator == Integrator::automatic &&
                    scene.sph.scheme == Scheme::summation_by_parts);

    // Step size from the operator itself, plus what the springs (explicit
    // like L) can add to its largest eigenvalue.
    step_eigenvalue   = stable_step_eigenvalue(*op, disc->volume(), rho);
    lambda_max        = step_eigenvalue.value + spring_bound;
    spring_eigenvalue = spring_bound;
    if (scene.sph.stabilization > 0)
      {
        // The damping beta (c_p / h) R is explicit like L: its rate enters
        // the bound (time_step_bound()). |eig(R)| <= max_a sum_b |R_ab|
        // (Gershgorin), R = phi - I.
        const auto &row_start = op->row_start();
        const auto &col       = op->col();
        const auto &phi       = op->reproducing_weights();
        double      r_max     = 0;
        for (unsigned int a = 0; a < n; ++a)
          {
            double off_diagonal = 0, self = 0;
            for (unsigned int k = row_start[a]; k < row_start[a + 1]; ++k)
              if (col[k] == a)
                self += phi[k];
              else
                off_diagonal += std::abs(phi[k]);
            r_max = std::max(r_max, off_diagonal + std::abs(self - 1));
          }
        damping_rate = scene.sph.stabilization * scene.material.p_wave_speed() /
                       scene.sph.h() * r_max;
      }
    const double bound      = time_step_bound();
    const double pulse_step = scene.pulse_step_limit();
    if (scene.time.time_step > 0)
      {
        if (scene.time.time_step > bound && !scene.time.force_time_step)
          scene.fail("Time",
                     "Time step",
                     format_number(scene.time.time_step) +
                       " exceeds the stability bound " + format_number(bound) +
                       " of the " +
                       (damping_rate > 0
                          ? std::string(fourth_order ? "fourth-order integrator"
                                                     : "leapfrog") +
                              " with the Stabilization's damping (4 / (mu + "
                              "sqrt(mu^2 + 4 omega^2)), mu = " +
                              format_number(damping_rate)
                        : fourth_order && spring_eigenvalue > 0
                          ? "fourth-order integrator with the damping layer's "
                            "explicit face springs (doc/theory.md, section 6; "
                            "springs' eigenvalue bound " +
                              format_number(spring_eigenvalue) +
                              ", operator's " +
                              format_number(lambda_max - spring_eigenvalue)
                        : fourth_order ? "fourth-order integrator (2 sqrt(3) / "
                                         "sqrt(lambda_max)"
                                       : "leapfrog (2 / sqrt(lambda_max)") +
                       ", lambda_max = omega^2 = " + format_number(lambda_max) +
                       ") for this operator; use at most the bound, or set "
                       "Force time step = true.");
        dt = scene.time.time_step;
      }
    else
      {
        // The fourth-order step is sqrt(3) times leapfrog's: at coarse
        // spacings it would sample the load's pulse with a handful of steps
        // (Lamb, spacing 0.5: 7 per pulse duration), and the pulse, not the
        // operator, would set the error. Keep 16 steps per Pulse duration,
        // 32 for the triangle: its kinks excite the lattice's fastest modes,
        // whose phase error adds up over their many periods (Lamb, spacing
        // 0.5, v_z over [0, 8] against dt = T / 128: 0.117 / 0.151 at the
        // centre / (2, 0, 0) at T / 16, 0.018 / 0.016 at T / 32; the c6
        // bump's 2D time error at T / 16 is 0.008 / 0.024, doc/theory.md
        // section 6).
        steps_per_pulse =
          fourth_order
            ? (scene.surface_load.time_function == "triangle" ? 32 : 16)
            : 4;
        const double cap   = 4 * pulse_step / steps_per_pulse;
        step_follows_pulse = cap < scene.time.safety_factor * bound;
        dt                 = std::min(scene.time.safety_factor * bound, cap);
      }
    // Land exactly on the end time.
    const unsigned int n_steps =
      std::max(1.0, std::ceil(scene.time.end_time / dt - 1e-9));
    dt = scene.time.end_time / n_steps;

    // The layer rows' g = d dt / 2.
    for (std::size_t k = 0; k < layer_particles.size(); ++k)
      layer_g[k] *= 0.5 * dt;
    for (const auto &row : damped_rows)
      {
        dealii::Tensor<2, dim> M = 0.5 * row.D;
        for (unsigned int d = 0; d < dim; ++d)
          M[d][d] += rho / dt;
        damped_inverse.push_back(dealii::invert(M));
      }

    // W_ab V_b on the operator's pattern (b != a): filter and deconvolution
    // only (the pattern of a matrix-free operator is built for it).
    if (scene.sph.smooths())
      {
        if (scene.sph.scheme == Scheme::summation_by_parts)
          {
            // Its operator's pattern is the lattice stencil (in 3D without
            // the diagonal neighbours): the kernel sums take a neighbour
            // list of the support.
            NeighborList list;
            list.build(std::vector<dealii::Point<dim>>(ps.position.begin(),
                                                       ps.position.begin() + n),
                       n,
                       disc->kernel().support_radius());
            smooth_start = std::move(list.start);
            smooth_col   = std::move(list.index);
          }
        else
          {
            smooth_start = op->row_start();
            smooth_col   = op->col();
          }
        const auto &row_start = smooth_start;
        const auto &col       = smooth_col;
        smoothing_weight.resize(col.size());
        for (unsigned int a = 0; a < n; ++a)
          for (unsigned int k = row_start[a]; k < row_start[a + 1]; ++k)
            {
              const unsigned int b = col[k];
              smoothing_weight[k] =
                b == a ? 0.0
                       : disc->kernel().value(
                           ps.position[a].distance(ps.position[b])) *
                           disc->volume()[b];
            }
      }

    // Receivers: the coincident particle if there is one, else quadratic
    // moving least squares, else (too few particles around) Shepard.
    const double R = disc->kernel().support_radius();
    for (const auto &coords : scene.receivers.points)
      {
        dealii::Point<dim> xr;
        for (unsigned int d = 0; d < dim; ++d)
          xr[d] = coords[d];
        ReceiverStencil st;
        st.nearest      = 1e300;
        unsigned int nn = 0;
        for (unsigned int b = 0; b < n; ++b)
          {
            const double r = xr.distance(ps.position[b]);
            if (r < st.nearest)
              {
                st.nearest = r;
                nn         = b;
              }
            if (r < R)
              {
                const double w = disc->kernel().value(r) * disc->volume()[b];
                st.raw.emplace_back(b, w);
                st.weight_sum += w;
              }
          }
        if (st.nearest < 1e-6 * ps.spacing)
          st.raw = {{nn, 1.0}};
        else if (moving_least_squares(xr,
                                      ps.position,
                                      n,
                                      ps.spacing,
                                      2,
                                      st.raw))
          // Quadratic: on that 2D Lamb scene 0.038 -> 0.0081 at (1.0625, 0)
          // against 0.0048 on a particle (cubic 0.021, quartic 0.0094).
          {}
        else if (st.raw.empty() || !(st.weight_sum > 0))
          // An empty Shepard stencil would record zeros silently.
          scene.fail("Receivers",
                     "Points",
                     "receiver " + std::to_string(stencils.size()) + " at " +
                       format_point(coords.data(), dim) +
                       " has no particle within the kernel support (radius " +
                       format_number(R) + ", SPH/Smoothing length " +
                       format_number(scene.sph.h()) +
                       "; nearest particle at distance " +
                       format_number(st.nearest) +
                       "); put it on a particle or raise Smoothing length.");
        else
          for (auto &w : st.raw)
            w.second /= st.weight_sum;
        st.n_particles = st.raw.size();
        // Sharpened: the same weights applied to the deconvolved field,
        // expanded over each particle's neighbours (eq. 35); without
        // deconvolution the raw weights.
        st.sharp = st.raw;
        if (!scene.sph.deconvolution)
          {
            stencils.push_back(std::move(st));
            continue;
          }
        const auto                    &row_start = smooth_start;
        const auto                    &col       = smooth_col;
        std::map<unsigned int, double> sharp;
        const double                   W0 = disc->kernel().value(0.0);
        for (const auto &w : st.raw)
          {
            const unsigned int c     = w.first;
            const double       alpha = disc->alpha()[c];
            const double scale = w.second / (alpha * W0 * disc->volume()[c]);
            sharp[c] += scale;
            for (unsigned int k = row_start[c]; k < row_start[c + 1]; ++k)
              sharp[col[k]] -= scale * alpha * smoothing_weight[k];
          }
        st.sharp.assign(sharp.begin(), sharp.end());
        stencils.push_back(std::move(st));
      }

    for (auto *state : {&u, &v_half, &v_now, &v_new, &force, &Lu})
      assign_on_huge_pages(*state, n * dim);
    fixed_next.assign(fixed.size() * dim, 0.0);
    fixed_velocity.assign(fixed.size() * dim, 0.0);
    impose_fixed_start();
    {
      std::vector<bool> loaded_row(n, false);
      for (const unsigned int a : loaded)
        loaded_row[a] = true;
      for (unsigned int a = 0; a < n; ++a)
        if (loaded_row[a] || fixed_index[a] >= 0)
          {
            work_rows.push_back(a);
            work_fixed.push_back(fixed_index[a]);
          }
      for (auto *state : {&work_force_prev, &work_p_prev, &work_Lu_prev})
        state->assign(work_rows.size() * dim, 0.0);
    }
    if (fourth_order)
      for (auto *state : {&Lf, &f_prev, &f_prev2})
        assign_on_huge_pages(*state, n * dim);
    if (fourth_order && load->active())
      for (auto *state : {&load_before, &load_after})
        assign_on_huge_pages(*state, n * dim);
    setup_seconds = std::chrono::duration<double>(
                      std::chrono::steady_clock::now() - setup_start)
                      .count();
  }

  template <int dim>
  SPHSolver<dim>::~SPHSolver() = default;

  template <int dim>
  std::string
  SPHSolver<dim>::time_step_note() const
  {
    if (!step_follows_pulse)
      return "";
    return " (the step follows the load's pulse: at most Pulse duration / " +
           std::to_string(steps_per_pulse) + ")";
  }

  template <int dim>
  double
  SPHSolver<dim>::time_step_bound() const
  {
    // Leapfrog on the modified operator A - dt^2/12 A^2 is stable while
    // dt^2 lambda (1 - dt^2 lambda / 12) <= 4 with 1 - dt^2 lambda / 12 >= 0,
    // i.e. for dt^2 lambda_max <= 12.
    //
    // The damping layer's face springs S are explicit and outside the
    // modified operator: the step is leapfrog on A - dt^2/12 A^2 + S, whose
    // largest eigenvalue is at most max_{x <= X} (x - x^2/12) / dt^2 +
    // sigma (Weyl; X = dt^2 lambda, sigma = lambda_max(S)). With x - x^2/12
    // <= 3 that is dt^2 sigma <= 1 where sigma <= lambda / 6, otherwise the
    // root of X - X^2/12 + dt^2 sigma = 4 below X = 6. (Counting sigma into
    // lambda under 2 sqrt(3) let a 2D layer box at spacing 0.5 grow at its
    // corners at 0.9 of that bound.)
    const double lambda = lambda_max - spring_eigenvalue,
                 sigma  = spring_eigenvalue;
    double undamped     = 2.0 / std::sqrt(lambda_max);
    if (fourth_order && sigma == 0)
      undamped = 2.0 * std::sqrt(3.0) / std::sqrt(lambda);
    else if (fourth_order && sigma <= lambda / 6)
      undamped = std::min(2.0 * std::sqrt(3.0) / std::sqrt(lambda),
                          1.0 / std::sqrt(sigma));
    else if (fourth_order)
      undamped =
        std::sqrt(8.0 / (lambda + sigma +
                         std::sqrt((lambda + sigma) * (lambda + sigma) -
                                   4.0 / 3.0 * lambda * lambda)));
    // An explicit damping of rate mu (u_tt = -omega^2 u - mu u_t, the
    // velocity lagged by half a step) is stable with leapfrog while
    // dt^2 omega^2 + 2 dt mu <= 4, i.e. dt <= 4 / (mu + sqrt(mu^2 + 4
    // omega^2)). The fourth-order step needs b + 2 dt mu <= 4 with b = x (1
    // - x / 12), x = dt^2 omega^2, for every omega up to the largest; b
    // peaks at 3 inside its undamped range, so with damping it keeps
    // leapfrog's bound (b <= x), not its sqrt(3).
    if (damping_rate <= 0)
      return undamped;
    const double mu = damping_rate;
    return 4 / (mu + std::sqrt(mu * mu + 4 * lambda_max));
  }

  template <int dim>
  void
  SPHSolver<dim>::set_state(const std::vector<double> &u0,
                            const std::vector<double> &v0)
  {
    u           = u0;
    v_half      = v0;
    v_now       = v0;
    time        = 0;
    step_number = 0;
    load_work = absorbed = work_ahead = 0;
    // The caller's state everywhere but on the fixed rows, which follow g.
    impose_fixed_start();
  }

  template <int dim>
  void
  SPHSolver<dim>::impose_fixed_start()
  {
    // Fixed rows start on their prescribed motion, as the FEM's do: u^0 =
    // g(0), v^{-1/2} = (g(0) - g(-dt)) / dt (the step moves them on to
    // g(t_{n+1}); starting at rest they jumped to g in the first step).
    for (std::size_t k = 0; k < fixed.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const auto       &x  = disc->particles().position[fixed[k]];
          const std::size_t i  = std::size_t(fixed[k]) * dim + d;
          const double      g0 = fixed_displacement(x, d, 0.0);
          const double      g1 = fixed_displacement(x, d, dt);
          if (!std::isfinite(g0) || !std::isfinite(g1))
            scene.fail("Boundary conditions",
                       "Fixed displacement",
                       "component " + std::to_string(d) + " is not finite at " +
                         format_point(&x[0], dim) + " at t = " +
                         (std::isfinite(g0) ? format_number(dt) : "0") + ".");
          // g(-dt), or where g is not defined before t = 0 the forward
          // difference (fixed_displacement's continuation), as the FEM does.
          u[i]      = g0;
          v_half[i] = (g0 - fixed_displacement(x, d, -dt)) / dt;
          v_now[i]  = v_half[i];
        }
  }

  template <int dim>
  void
  SPHSolver<dim>::compute_forces(const double t)
  {
    op->vmult(Lu, u);
    // Without loads the force is L u itself: no copy on the stepping path.
    if (load->active())
      {
        force = Lu;
        load->add_to(t, force);
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::correct_force(const std::vector<double> &f)
  {
    // rho u_tt = f = L u + F gives rho u_tttt = L f / rho + F_tt, and
    // u^{n+1} - 2 u^n + u^{n-1} = dt^2 u_tt + dt^4 / 12 u_tttt + O(dt^6):
    // the leapfrog update with f + dt^2 / 12 (L f / rho + F_tt) is fourth
    // order. Here Lf = L f + rho F_tt; advance() adds it to f in the velocity
    // update itself (one pass over the vectors less than a corrected copy).
    // F_tt by the central second difference of the loads (its error enters
    // at dt^4 only); on fixed particles f is the prescribed rho g_tt in L f
    // (their own rows are overwritten by g anyway), kept in `corrected`.
    const double rho = scene.material.density;
    if (!fixed.empty())
      {
        corrected = f;
        for (const unsigned int a : fixed)
          for (unsigned int d = 0; d < dim; ++d)
            {
              const auto &x          = disc->particles().position[a];
              corrected[a * dim + d] = rho *
                                       (fixed_displacement(x, d, time + dt) -
                                        2 * fixed_displacement(x, d, time) +
                                        fixed_displacement(x, d, time - dt)) /
                                       (dt * dt);
            }
        op->vmult(Lf, corrected);
      }
    else
      op->vmult(Lf, f);
    if (load->active())
      {
        // add_to touches the loaded rows only: clear just those.
        for (const unsigned int a : loaded)
          for (unsigned int d = 0; d < dim; ++d)
            load_before[a * dim + d] = load_after[a * dim + d] = 0;
        load->add_to(time - dt, load_before);
        load->add_to(time + dt, load_after);
        for (const unsigned int a : loaded)
          for (unsigned int d = 0; d < dim; ++d)
            {
              const std::size_t i = a * dim + d;
              Lf[i] += rho *
                       (load_after[i] - 2 * (f[i] - Lu[i]) + load_before[i]) /
                       (dt * dt);
            }
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::compute_stabilization()
  {
    // beta (c_p / h) rho R v^{n-1/2}, lagged by half a step like the
    // explicit part of the scheme (doc/theory.md).
    const auto        &row_start = op->row_start();
    const auto        &col       = op->col();
    const auto        &phi       = op->reproducing_weights();
    const unsigned int n         = disc->n_particles();
    const double eta = scene.sph.stabilization * scene.material.p_wave_speed() /
                       scene.sph.h() * scene.material.density;
    stab_force.resize(n * dim);

// clang-format off
#pragma omp parallel for schedule(static)
    // clang-format on
    for (unsigned int a = 0; a < n; ++a)
      {
        double r[dim] = {};
        for (unsigned int k = row_start[a]; k < row_start[a + 1]; ++k)
          for (unsigned int d = 0; d < dim; ++d)
            r[d] += phi[k] * v_half[col[k] * dim + d];
        for (unsigned int d = 0; d < dim; ++d)
          stab_force[a * dim + d] = eta * (r[d] - v_half[a * dim + d]);
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::apply_filter(std::vector<double> &field) const
  {
    // Conservative smoothing (eq. 33), Jacobi-style from a copy: U += alpha
    // (mean - U). The paper's mean is the Shepard average over b != a; the
    // consistent scheme uses its quadratic-reproducing MLS weights, so the
    // filter leaves quadratic fields untouched and only damps the rough
    // part.
    const double       af        = scene.sph.filter_coefficient;
    const auto        &phi       = op->reproducing_weights();
    const bool         mls       = !phi.empty();
    const auto        &row_start = mls ? op->row_start() : smooth_start;
    const auto        &col       = mls ? op->col() : smooth_col;
    const unsigned int n         = disc->n_particles();
    // The new values go to a scratch vector that is then swapped in: no
    // allocation and no copy per call.
    const std::vector<double> &old = field;
    filter_scratch.resize(field.size());
// clang-format off
#pragma omp parallel for schedule(static)
    // clang-format on
    for (unsigned int a = 0; a < n; ++a)
      {
        double mean[dim] = {}, wsum = 0;
        for (unsigned int k = row_start[a]; k < row_start[a + 1]; ++k)
          {
            const double w = mls ? phi[k] : smoothing_weight[k];
            wsum += w;
            for (unsigned int d = 0; d < dim; ++d)
              mean[d] += w * old[col[k] * dim + d];
          }
        for (unsigned int d = 0; d < dim; ++d)
          filter_scratch[a * dim + d] =
            old[a * dim + d] +
            (wsum != 0 ? af * (mean[d] / wsum - old[a * dim + d]) : 0.0);
      }
    field.swap(filter_scratch);
  }

  template <int dim>
  std::vector<double>
  SPHSolver<dim>::deconvolve(const std::vector<double> &field) const
  {
    const auto         &row_start = smooth_start;
    const auto         &col       = smooth_col;
    const unsigned int  n         = disc->n_particles();
    const double        W0        = disc->kernel().value(0.0);
    std::vector<double> result(field.size());
// clang-format off
#pragma omp parallel for schedule(static)
    // clang-format on
    for (unsigned int a = 0; a < n; ++a)
      {
        // With the boundary kernel correction alpha_a the smoothed field
        // of a particle is sum_b alpha_a W_ab V_b u_b, so alpha_a enters
        // both the neighbour sum and the self weight.
        const double alpha = disc->alpha()[a];
        double       s[dim];
        for (unsigned int d = 0; d < dim; ++d)
          s[d] = field[a * dim + d];
        for (unsigned int k = row_start[a]; k < row_start[a + 1]; ++k)
          for (unsigned int d = 0; d < dim; ++d)
            s[d] -= alpha * smoothing_weight[k] * field[col[k] * dim + d];
        for (unsigned int d = 0; d < dim; ++d)
          result[a * dim + d] = s[d] / (alpha * W0 * disc->volume()[a]);
      }
    return result;
  }

  template <int dim>
  void
  SPHSolver<dim>::advance(const bool with_energy)
  {
    advance(with_energy, {});
  }

  template <int dim>
  void
  SPHSolver<dim>::advance(const bool                   with_energy,
                          const std::function<void()> &at_level_n)
  {
    step(with_energy, at_level_n, true);
  }

  template <int dim>
  void
  SPHSolver<dim>::step(const bool                   with_energy,
                       const std::function<void()> &at_level_n,
                       const bool                   move_on)
  {
    const unsigned int n   = disc->n_particles();
    const double       rho = scene.material.density;
    compute_forces(time);
    // f^n: L u, or the force with the loads (compute_forces).
    std::vector<double>       &f_level = load->active() ? force : Lu;
    const std::vector<double> &f_plain = f_level;
    if (scene.sph.stabilization > 0)
      compute_stabilization();
    if (fourth_order)
      correct_force(f_plain);

    // One pass computes v^{n+1/2} and v^n for every row from the force the
    // update uses, f^n + c Lf (fourth order, c = dt^2 / (12 rho)) or f^n
    // (leapfrog), plus the stabilization; the damped and layer rows are then
    // redone, v^n with them. The vector loops work on local pointers and
    // constants: a store through a double* may alias the member dt, which
    // otherwise is reloaded (and divided) per element and keeps the loop
    // scalar.
    const std::size_t n_values = u.size();
    const double      dt_local = dt, dt_rho = dt / rho;
    const double      c_rho = dt * dt / 12 / rho, c = dt_local / (12 * rho);
    double *const vn = v_new.data(), *const vnow = v_now.data();
    const double *const vh = v_half.data(), *const fa = f_plain.data();
    const double *const lf = fourth_order ? Lf.data() : nullptr;
    const double *const sf = stab_force.empty() ? nullptr : stab_force.data();
    // v^n: the mean of the half steps is u_t + dt^2/6 u_ttt + O(dt^4);
    // the fourth-order integrator removes the dt^2 term with u_ttt from
    // the one-sided second difference (3 f^n - 4 f^{n-1} + f^{n-2}) / (2 dt
    // rho), so receivers and energies keep its order.
    const bool          history  = fourth_order && step_number >= 2;
    const double *const f0       = f_plain.data();
    const double *const f1       = history ? f_prev.data() : nullptr;
    const double *const f2       = history ? f_prev2.data() : nullptr;
    const auto          force_at = [=](const std::size_t i) {
      return lf ? fa[i] + c_rho * lf[i] : fa[i];
    };
    const auto level_n = [=](const std::size_t i) {
      return history
               ? 0.5 * (vn[i] + vh[i]) - c * (3 * f0[i] - 4 * f1[i] + f2[i])
               : 0.5 * (vn[i] + vh[i]);
    };
    // The four common cases as straight vector loops (the flags out of the
    // loop body); the stabilization (consistent scheme only) in the general
    // one.
    if (sf == nullptr && lf != nullptr && history)
      {
// clang-format off
#pragma omp parallel for simd schedule(static)
        // clang-format on
        for (std::size_t i = 0; i < n_values; ++i)
          {
            vn[i] = vh[i] + dt_rho * (fa[i] + c_rho * lf[i]);
            vnow[i] =
              0.5 * (vn[i] + vh[i]) - c * (3 * f0[i] - 4 * f1[i] + f2[i]);
          }
      }
    else if (sf == nullptr && lf != nullptr)
      {
// clang-format off
#pragma omp parallel for simd schedule(static)
        // clang-format on
        for (std::size_t i = 0; i < n_values; ++i)
          {
            vn[i]   = vh[i] + dt_rho * (fa[i] + c_rho * lf[i]);
            vnow[i] = 0.5 * (vn[i] + vh[i]);
          }
      }
    else if (sf == nullptr)
      {
// clang-format off
#pragma omp parallel for simd schedule(static)
        // clang-format on
        for (std::size_t i = 0; i < n_values; ++i)
          {
            vn[i]   = vh[i] + dt_rho * fa[i];
            vnow[i] = 0.5 * (vn[i] + vh[i]);
          }
      }
    else
      {
// clang-format off
#pragma omp parallel for schedule(static)
        // clang-format on
        for (std::size_t i = 0; i < n_values; ++i)
          {
            vn[i]   = vh[i] + dt_rho * force_at(i) + dt_rho * sf[i];
            vnow[i] = level_n(i);
          }
      }
    const auto &rows = damped_rows;
    for (unsigned int r = 0; r < rows.size(); ++r)
      {
        const unsigned int     a = rows[r].a;
        dealii::Tensor<1, dim> rhs, vm;
        for (unsigned int d = 0; d < dim; ++d)
          vm[d] = v_half[a * dim + d];
        for (unsigned int d = 0; d < dim; ++d)
          rhs[d] = rho / dt * vm[d] + force_at(a * dim + d) +
                   (sf ? sf[a * dim + d] : 0.0);
        rhs -= 0.5 * (rows[r].D * vm);
        if (!damped_spring.empty())
          {
            dealii::Tensor<1, dim> ua;
            for (unsigned int d = 0; d < dim; ++d)
              ua[d] = u[a * dim + d];
            rhs -= damped_spring[r] * ua;
          }
        const auto vp = damped_inverse[r] * rhs;
        for (unsigned int d = 0; d < dim; ++d)
          {
            vn[a * dim + d]   = vp[d];
            vnow[a * dim + d] = level_n(a * dim + d);
          }
      }
    // Layer rows: rho (v+ - v-) / dt = f - rho d (v+ + v-) / 2. With the
    // explicit value e = v- + dt f / rho already in v_new, v+ = (e - g v-) /
    // (1 + g), g = d dt / 2: unconditionally stable, no extra force pass.
    // Without a layer the parallel region is not even entered.
    if (!layer_particles.empty())
      {
// clang-format off
#pragma omp parallel for schedule(static)
        // clang-format on
        for (std::size_t k = 0; k < layer_particles.size(); ++k)
          {
            const std::size_t i0 = std::size_t(layer_particles[k]) * dim;
            const double      g  = layer_g[k];
            for (unsigned int d = 0; d < dim; ++d)
              {
                vn[i0 + d]   = (vn[i0 + d] - g * vh[i0 + d]) / (1.0 + g);
                vnow[i0 + d] = level_n(i0 + d);
              }
          }
      }

    // Fixed rows follow g: v^{n+1/2} = (g(t_{n+1}) - g(t_n)) / dt, set with
    // u^{n+1} = g(t_{n+1}) at the end of the step, and v^n the mean of it and
    // the prescribed v^{n-1/2} in v_half (the update above computed them
    // from the elastic force of the row, without its reaction).
    for (std::size_t k = 0; k < fixed.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const auto  &x  = disc->particles().position[fixed[k]];
          const double g1 = fixed_displacement(x, d, time + dt);
          // The scene's expression, not an instability (NaN reached the
          // state otherwise, and the energy check blamed the step).
          if (!std::isfinite(g1))
            scene.fail("Boundary conditions",
                       "Fixed displacement",
                       "component " + std::to_string(d) + " is not finite at " +
                         format_point(&x[0], dim) +
                         " at t = " + format_number(time + dt) +
                         " (the SPH needs it from t = 0 to End time).");
          const std::size_t i     = std::size_t(fixed[k]) * dim + d;
          fixed_next[k * dim + d] = g1;
          fixed_velocity[k * dim + d] =
            (g1 - fixed_displacement(x, d, time)) / dt;
          vn[i]   = fixed_velocity[k * dim + d];
          vnow[i] = 0.5 * (vh[i] + vn[i]);
        }

    // The energy balance of the step (doc/theory.md, "The discrete energy
    // balance"). Every row reads rho V (v^{n+1/2} - v^{n-1/2}) / dt = S u^n +
    // G^n with S = V (L + c_rho L L) (V L alone for leapfrog) and G^n the
    // rest: loads, reactions, dashpots, layer, stabilization. For a
    // volume-symmetric L the invariant E^n = 1/2 v^{n-1/2} M v^{n+1/2} - 1/2
    // u^n S u^n changes by dt/2 v^{n+1/2} . (G^n + G^{n+1}) per step, which
    // is what the work and absorbed sums add up.
    const auto  &V        = disc->volume();
    const double c_energy = fourth_order ? c_rho : 0.0;
    {
      // Loads and reactions over [t_{n-1}, t_n], closed now that L u^n is
      // known: G = (a part on the work rows) + c_rho V L P, and by the
      // symmetry of V L the second part's work is c_rho V P . L v^{n-1/2},
      // with L v^{n-1/2} = (L u^n - L u^{n-1}) / dt on the work rows only.
      const std::vector<double> &input =
        corrected.empty() ? f_plain : corrected;
      const bool   load_tt = fourth_order && load->active();
      const double inv_dt2 = 1.0 / (dt * dt);
      double       w = 0, ahead = 0;
      for (std::size_t k = 0; k < work_rows.size(); ++k)
        {
          const unsigned int a = work_rows[k];
          for (unsigned int d = 0; d < dim; ++d)
            {
              const std::size_t i = std::size_t(a) * dim + d, j = k * dim + d;
              const double      p = input[i] - Lu[i];
              // rho F_tt, the part of Lf that is not L applied to its input
              // (from f - L u, the load, as correct_force() has it: on a
              // loaded fixed row p is rho g_tt - L u instead).
              const double ftt =
                load_tt ? rho *
                            (load_after[i] - 2 * (f_plain[i] - Lu[i]) +
                             load_before[i]) *
                            inv_dt2
                        : 0.0;
              const double g =
                work_fixed[k] >= 0
                  ? V[a] *
                      (rho * (vn[i] - vh[i]) / dt -
                       (Lu[i] + (fourth_order ? c_rho * (Lf[i] - ftt) : 0)))
                  : V[a] * (p + c_energy * ftt);
              ahead += vn[i] * g;
              if (step_number > 0)
                w += vh[i] * (work_force_prev[j] + g) +
                     c_energy * V[a] * (work_p_prev[j] + p) *
                       (Lu[i] - work_Lu_prev[j]) / dt;
              work_force_prev[j] = g;
              work_p_prev[j]     = p;
              work_Lu_prev[j]    = Lu[i];
            }
        }
      load_work += 0.5 * dt * w;
      // The half step after t_n without its L P part: enough for the scale
      // of the instability check.
      work_ahead = load_work + 0.5 * dt * ahead;
    }
    // Dissipation Q^n (level n, with vbar = (v^{n-1/2} + v^{n+1/2}) / 2):
    // its work splits into the half step before t_n, v^{n-1/2} . Q^n, and
    // the one after, v^{n+1/2} . Q^n.
    double     q_before = 0, q_after = 0;
    const auto dissipate = [&](const std::size_t i, const double q) {
      q_before += vh[i] * q;
      q_after += vn[i] * q;
    };
    if (!stab_force.empty())
      for (std::size_t i = 0; i < n_values; ++i)
        dissipate(i, -V[i / dim] * stab_force[i]);
    for (const auto &row : rows)
      {
        dealii::Tensor<1, dim> vbar;
        for (unsigned int d = 0; d < dim; ++d)
          vbar[d] = 0.5 * (vn[row.a * dim + d] + vh[row.a * dim + d]);
        const auto q = V[row.a] * (row.D * vbar);
        for (unsigned int d = 0; d < dim; ++d)
          dissipate(row.a * dim + d, q[d]);
      }
    // The layer's rho d vbar, with rho d = 2 rho g / dt.
    for (std::size_t k = 0; k < layer_particles.size(); ++k)
      {
        const unsigned int a = layer_particles[k];
        for (unsigned int d = 0; d < dim; ++d)
          {
            const std::size_t i = std::size_t(a) * dim + d;
            dissipate(i,
                      V[a] * 2.0 * rho * layer_g[k] / dt * 0.5 *
                        (vn[i] + vh[i]));
          }
      }
    if (with_energy)
      {
        double ke = 0, se = 0, ke_level = 0, se_modified = 0;
        for (unsigned int a = 0; a < n; ++a)
          for (unsigned int d = 0; d < dim; ++d)
            {
              const std::size_t i = a * dim + d;
              ke += 0.5 * rho * V[a] * vh[i] * vn[i];
              ke_level += 0.5 * rho * V[a] * v_now[i] * v_now[i];
              se -= 0.5 * V[a] * u[i] * Lu[i];
              se_modified -= 0.5 * c_energy * V[a] * Lu[i] * Lu[i];
            }
        // The face springs' energy is strain energy (they act like L).
        for (std::size_t r = 0; r < damped_spring.size(); ++r)
          {
            const unsigned int     a = rows[r].a;
            dealii::Tensor<1, dim> ua;
            for (unsigned int d = 0; d < dim; ++d)
              ua[d] = u[a * dim + d];
            se += 0.5 * V[a] * (ua * (damped_spring[r] * ua));
          }
        last_energy = {step_number,
                       time,
                       ke,
                       se + se_modified,
                       load_work,
                       absorbed + 0.5 * dt * q_before,
                       ke_level + se};
        if (step_number == 0)
          reference_energy = std::abs(ke_level + se);
      }
    absorbed += 0.5 * dt * (q_before + q_after);

    if (at_level_n)
      at_level_n();
    if (!move_on)
      return;

    std::swap(v_half, v_new);
    if (scene.sph.filter_coefficient > 0 &&
        scene.sph.filter_field == FilterField::velocity)
      apply_filter(v_half);
    {
      // After the swap v_half holds v^{n+1/2}.
      double *const       uv     = u.data();
      const double *const vh_new = v_half.data();
// clang-format off
#pragma omp parallel for simd schedule(static)
      // clang-format on
      for (std::size_t i = 0; i < n_values; ++i)
        uv[i] += dt_local * vh_new[i];
    }
    if (scene.sph.filter_coefficient > 0 &&
        scene.sph.filter_field == FilterField::displacement)
      apply_filter(u);

    for (std::size_t k = 0; k < fixed.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const std::size_t i = std::size_t(fixed[k]) * dim + d;
          u[i]                = fixed_next[k * dim + d];
          v_half[i]           = fixed_velocity[k * dim + d];
        }
    // f^n becomes f^{n-1} by a swap, not a copy: the vector it came from (L
    // u, or the force with the loads) is rewritten whole by the next
    // compute_forces.
    if (fourth_order)
      {
        f_prev2.swap(f_prev);
        f_prev.swap(f_level);
      }
    // t_n = n dt, not a running sum (whose round-off left the last sample
    // at 2.9999999999999973 for End time 3), and the last step on End time.
    ++step_number;
    time = step_number * dt;
    if (std::abs(time - scene.time.end_time) <= 1e-9 * dt)
      time = scene.time.end_time;
  }

  template <int dim>
  void
  SPHSolver<dim>::record_receivers()
  {
    sample_times.push_back(time);
    const std::vector<double> start =
      step_number == 0 ? start_velocity(v_half, v_now, fixed, dim)
                       : std::vector<double>();
    const std::vector<double> &velocity = step_number == 0 ? start : v_now;
    const auto                 sample =
      [this,
       &velocity](const std::vector<std::pair<unsigned int, double>> &weights,
                  std::vector<double>                                &out) {
        double uu[dim] = {}, vv[dim] = {};
        for (const auto &w : weights)
          for (unsigned int d = 0; d < dim; ++d)
            {
              uu[d] += w.second * u[w.first * dim + d];
              vv[d] += w.second * velocity[w.first * dim + d];
            }
        out.insert(out.end(), uu, uu + dim);
        out.insert(out.end(), vv, vv + dim);
      };
    for (const auto &st : stencils)
      {
        sample(st.raw, samples_raw);
        sample(st.sharp, samples_sharp);
      }
  }

  template <int dim>
  void
  SPHSolver<dim>::record_surface()
  {
    const auto &times = scene.receivers.surface_times;
    if (times.empty())
      return;
    const auto &ps = disc->particles();
    if (surface.points.empty())
      {
        surface.resolution = ps.spacing;
        for (unsigned int a = 0; a < disc->n_particles(); ++a)
          for (unsigned int p = ps.patch_start[a]; p < ps.patch_start[a + 1];
               ++p)
            if (scene.boundary.kind(ps.patches[p].boundary_id) ==
                BoundaryKind::free)
              {
                surface_particles.push_back(a);
                surface.points.push_back(ps.position[a]);
                break;
              }
      }
    // Each requested time once, at the level nearest to it: u(T) = u^n +
    // tau v^n + tau^2 / 2 a^n, tau = T - t_n, a^n = (v^{n+1/2} - v^{n-1/2}) /
    // dt (third order; the first-order sample u^n + tau v^n moved SW4's
    // measure on the point-force scene at spacing 0.1, t = 2, from 0.163 to
    // 0.152).
    for (const double T : times)
      if (std::abs(T - time) <= 0.5 * dt * (1 + 1e-9) &&
          std::find(surface.times.begin(), surface.times.end(), T) ==
            surface.times.end())
        {
          // The method's output field at T, deconvolved when that is on.
          std::vector<double> field(u);
          const double        tau = T - time;
          for (std::size_t i = 0; i < u.size(); ++i)
            field[i] +=
              tau * v_now[i] + 0.5 * tau * tau / dt * (v_new[i] - v_half[i]);
          if (scene.sph.deconvolution)
            field = deconvolve(field);
          surface.times.push_back(T);
          for (const unsigned int a : surface_particles)
            surface.values.push_back(field[a * dim + dim - 1]);
        }
  }

  template <int dim>
  void
  SPHSolver<dim>::check_stability(const EnergyRow &e) const
  {
    // The energy of level n itself: the invariant of the step is conserved
    // even by a step beyond the bound (the growing modes make it
    // indefinite), so it cannot show a blow-up. That energy holds the mean
    // of v^{n -+ 1/2}, i.e. the half step after t_n, which the work up to
    // t_n lacks: under a load that starts smoothly (c6 bump, F ~ t^7) the
    // work is zero at step 1 while that energy is not, and a check there
    // stopped healthy runs. The scale also takes the work with that half
    // step.
    const double total = e.level_energy;
    const double scale =
      std::max({reference_energy, e.load_work, work_ahead, 1e-300});
    if (std::isfinite(total) && total < 1e3 * scale)
      return;
    // Where: the particle with the largest velocity.
    unsigned int worst = 0;
    double       vmax  = -1;
    for (unsigned int a = 0; a < disc->n_particles(); ++a)
      {
        double s = 0;
        for (unsigned int d = 0; d < dim; ++d)
          s += v_now[a * dim + d] * v_now[a * dim + d];
        if (!std::isfinite(s))
          s = 1e308;
        if (s > vmax)
          {
            vmax  = s;
            worst = a;
          }
      }
    std::ostringstream msg;
    const auto        &x = disc->particles().position[worst];
    msg << "at step " << e.step << ", t = " << e.time << ", the energy is "
        << total
        << (std::isfinite(total)
              ? " (more than 1000 times the initial energy and the work of "
                "the loads, " +
                  format_number(
                    std::max({reference_energy, e.load_work, work_ahead})) +
                  ")"
              : std::string(" (not a number)"))
        << ". It grows fastest at particle " << worst << " at (";
    for (unsigned int d = 0; d < dim; ++d)
      msg << (d ? ", " : "") << x[d];
    msg << ")" << (disc->on_boundary(worst) ? ", on the boundary" : "")
        << ". Likely cause: ";
    // A prescribed motion that is not a number at some time of the run.
    std::string undefined_motion;
    for (std::size_t k = 0; k < fixed.size() && undefined_motion.empty(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const auto &p = disc->particles().position[fixed[k]];
          for (const double t : {time, time + dt})
            if (undefined_motion.empty() &&
                !std::isfinite(fixed_displacement(p, d, t)))
              undefined_motion = "Boundary conditions/Fixed displacement "
                                 "is not finite at t = " +
                                 format_number(t) + " at " +
                                 format_point(&p[0], dim) + ".";
        }
    if (!undefined_motion.empty())
      msg << undefined_motion;
    else if (dt > time_step_bound())
      msg << "the time step " << dt << " exceeds the stability bound "
          << time_step_bound() << ".";
    else if (scene.sph.stabilization > 0)
      // Its damping is explicit (lagged by half a step): the steps can grow
      // where the damped spectrum does not (a free 7^2 box at 0.3: no
      // growing mode, runs at any fraction of the bound grow at 0.001 to
      // 0.003 per unit time; the 2D default box fails at t = 66 / 128 with
      // 0.3 / 3, at any Safety factor).
      msg << "a growing mode of the consistent scheme (its boundary terms "
             "are not symmetric) that the Stabilization "
          << scene.sph.stabilization << " does not remove: "
          << (dim == 3 ? "in 3D its static edge and corner modes are beyond "
                         "any damping"
                       : "its damping is explicit, and lagged by half a step "
                         "it leaves slow growth on larger boxes at any time "
                         "step")
          << " (doc/stability.md). "
          << (scene.sph.filter_coefficient > 0 ? "Raise Filter coefficient"
                                               : "Add Filter coefficient")
          << ", or use Scheme = summation by parts (symmetric, no growing "
             "mode); a growth within a few steps points to the step instead "
             "(its bound only estimates the damping rate): lower Safety "
             "factor.";
    else if (scene.sph.scheme == Scheme::weak_form ||
             scene.sph.scheme == Scheme::summation_by_parts)
      msg << "the operator of this scheme is symmetric and negative "
             "semidefinite, so only the time step, a prescribed motion or "
             "the loads can feed a growth; check them (and Safety "
             "factor).";
    else if (scene.sph.filter_coefficient == 0)
      msg << "a growing mode of the operator (its boundary terms are not "
             "symmetric, see doc/stability.md); raise Filter coefficient "
             "(the paper uses 0.1).";
    else
      msg << "a growing mode of the operator that the filter does not damp "
             "(see doc/stability.md); raise Filter coefficient or reduce "
             "Smoothing length / Particle spacing.";
    throw InstabilityError(msg.str());
  }

  template <int dim>
  void
  SPHSolver<dim>::run(std::ostream &log)
  {
    using clock                = std::chrono::steady_clock;
    const unsigned int n_steps = std::lround(scene.time.end_time / dt);
    const unsigned int n       = disc->n_particles();
    const auto        &nb      = disc->neighbors();
    unsigned int       nmin = 1u << 31, nmax = 0;
    for (unsigned int a = 0; a < n; ++a)
      {
        nmin = std::min(nmin, nb.n_neighbors(a));
        nmax = std::max(nmax, nb.n_neighbors(a));
      }
    log << "SPH: " << n << " particles (+" << disc->particles().n_virtual()
        << " virtual), ";
    if (nb.index.empty())
      log << "no neighbour lists (lattice operator)\n";
    else
      log << "neighbours per particle " << nmin << " / "
          << double(nb.index.size()) / n << " / " << nmax
          << " (min / mean / max)\n";
    log << "SPH: dt = " << dt << ", stability bound " << time_step_bound()
        << " (ratio " << dt / time_step_bound() << "; "
        << (step_eigenvalue.lanczos ? "Lanczos" : "power iteration") << ", "
        << step_eigenvalue.applications << " operator applications), "
        << n_steps << " steps to t = " << scene.time.end_time;
    log << time_step_note() << std::endl;

    const std::string dir = scene.output.directory +
                            (scene.output.directory.empty() ? "" : "/") + "sph";
    const double sample_interval = scene.receivers.interval;
    const double snap_interval   = scene.output.snapshot_interval;
    double       next_sample = 0, next_snap = 0;
    std::vector<std::pair<double, std::string>> pvd;
    const auto                                  snapshot = [&]() {
      std::filesystem::create_directories(dir);
      std::vector<double> id(n, -1), vol = disc->volume(), area(n, 0);
      const auto         &ps = disc->particles();
      for (unsigned int a = 0; a < n; ++a)
        if (ps.on_boundary(a))
          {
            id[a] = ps.patches[ps.patch_start[a]].boundary_id;
            area[a] = disc->vector_area(a).norm();
          }
      std::vector<dealii::Point<dim>> pts(ps.position.begin(),
                                          ps.position.begin() + n);
      const std::vector<double>       start =
        step_number == 0 ? start_velocity(v_half, v_now, fixed, dim)
                                                                : std::vector<double>();
      std::vector<ParticleField> fields = {{"displacement", dim, &u},
                                           {"velocity",
                                            dim,
                                            step_number == 0 ? &start : &v_now},
                                           {"boundary_id", 1, &id},
                                           {"volume", 1, &vol},
                                           {"area", 1, &area}};
      std::vector<double>        sharp;
      if (scene.sph.deconvolution)
        {
          sharp = deconvolve(u);
          fields.push_back({"displacement_sharpened", dim, &sharp});
        }
      const std::string name =
        "particles_" + std::to_string(pvd.size()) + ".vtu";
      write_particle_vtu(dir + "/" + name, pts, fields, time);
      pvd.emplace_back(time, name);
    };

    const double setup_s       = setup_seconds;
    double       output_s      = 0;
    auto         last_progress = clock::now();
    const auto   step_start    = clock::now();
    // Steps 0 .. n_steps-1 move to t_end; the last pass computes level
    // n_steps (v^n needs the next half step) and samples it.
    for (unsigned int s = 0; s <= n_steps; ++s)
      {
        stop_if_requested("SPH", s, time);
        const bool want_sample =
          sample_interval == 0 || time >= next_sample - 1e-9 * dt;
        const bool want_energy =
          scene.output.energy_interval > 0 &&
          (s % scene.output.energy_interval == 0 || s == n_steps);
        // Snapshots keep their own schedule (as the FEM's do), also when it
        // is finer than the receivers'.
        const bool want_snap =
          snap_interval > 0 && time >= next_snap - 1e-9 * dt;
        const bool check = want_energy || s % 50 == 0 || s == n_steps;
        // The last pass stops at level n_steps: the solver stays at End
        // time (u^n and v^n), as the FEM's run does.
        step(
          check,
          [&]() {
            record_surface();
            if (!want_sample && !want_snap)
              return;
            const auto t0 = clock::now();
            if (want_sample)
              {
                record_receivers();
                next_sample = sample_interval *
                              (std::floor(time / sample_interval + 1e-6) + 1);
              }
            if (want_snap)
              {
                snapshot();
                next_snap =
                  snap_interval * (std::floor(time / snap_interval + 1e-6) + 1);
              }
            output_s +=
              std::chrono::duration<double>(clock::now() - t0).count();
          },
          s < n_steps);
        if (check)
          {
            check_stability(last_energy);
            if (want_energy)
              energy_rows.push_back(last_energy);
          }
        const auto now = clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() > 2.0)
          {
            const double elapsed =
              std::chrono::duration<double>(now - step_start).count();
            log << "  SPH step " << s << " / " << n_steps
                << ", t = " << std::setprecision(4) << time << " ("
                << std::setprecision(3) << 100.0 * s / n_steps << " %), ETA "
                << elapsed * (n_steps - s) / std::max(1u, s) << " s, energy "
                << last_energy.kinetic + last_energy.strain
                << std::setprecision(6) << "\n";
            last_progress = now;
          }
      }
    const double stepping_s =
      std::chrono::duration<double>(clock::now() - step_start).count() -
      output_s;

    // Outputs, written only after the run succeeded.
    const auto t_out = clock::now();
    std::filesystem::create_directories(dir);
    {
      const auto raw = traces(false);
      raw.write_csv(dir + "/receivers_raw.csv");
      const auto out = traces(scene.sph.deconvolution);
      out.write_csv(dir + "/receivers.csv");
      out.write_hdf5(dir + "/receivers.h5", &raw);
    }
    if (!surface.empty())
      surface.write_csv(dir + "/surface.csv");
    if (!energy_rows.empty())
      {
        EnergySeries series;
        for (const auto &e : energy_rows)
          series.add(
            {e.step, e.time, e.kinetic, e.strain, e.load_work, e.absorbed});
        series.write_csv(dir + "/energy.csv");
      }
    if (!pvd.empty())
      write_pvd(dir + "/particles.pvd", pvd);
    {
      std::ofstream out(dir + "/receiver_stencils.csv");
      out << "receiver,n_particles,weight_sum,nearest_distance\n";
      for (unsigned int r = 0; r < stencils.size(); ++r)
        out << r << "," << stencils[r].n_particles << ","
            << stencils[r].weight_sum << "," << stencils[r].nearest << "\n";
      close_checked(out, dir + "/receiver_stencils.csv");
    }
    output_s += std::chrono::duration<double>(clock::now() - t_out).count();
    summary_values = {{"particles", n},
                      {"virtual_particles", disc->particles().n_virtual()},
                      {"neighbors_min", nmin},
                      {"neighbors_mean", double(nb.index.size()) / n},
                      {"neighbors_max", nmax},
                      {"dt", dt},
                      {"dt_bound", time_step_bound()},
                      {"dt_ratio", dt / time_step_bound()},
                      {"steps", n_steps},
                      {"setup_s", setup_s},
                      {"stepping_s", stepping_s},
                      {"output_s", output_s},
                      {"particle_steps_per_s",
                       n * double(n_steps) / stepping_s},
                      {"operator_bytes", double(op->memory_consumption())}};
    {
      std::ofstream out(dir + "/summary.json");
      out << std::setprecision(10) << "{\n  \"method\": \"sph\"";
      for (const auto &v : summary_values)
        out << ",\n  \"" << v.first << "\": " << json_number(v.second);
      out << "\n}\n";
      close_checked(out, dir + "/summary.json");
    }
    log << "SPH: " << n_steps << " steps in " << stepping_s << " s ("
        << n * double(n_steps) / stepping_s / 1e6
        << " M particle-steps/s), set-up " << setup_s << " s, output "
        << output_s << " s; results in " << dir << "/\n";
  }

  template <int dim>
  ReceiverSeries<dim>
  SPHSolver<dim>::traces(const bool sharpened) const
  {
    std::vector<dealii::Point<dim>> points;
    for (const auto &p : scene.receivers.points)
      {
        dealii::Point<dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = p[d];
        points.push_back(x);
      }
    ReceiverSeries<dim> series(points);
    const unsigned int  n_r = stencils.size();
    const auto         &src = sharpened ? samples_sharp : samples_raw;
    for (unsigned int k = 0; k < sample_times.size(); ++k)
      {
        std::vector<dealii::Tensor<1, dim>> u(n_r), v(n_r);
        for (unsigned int r = 0; r < n_r; ++r)
          for (unsigned int d = 0; d < dim; ++d)
            {
              u[r][d] = src[(k * n_r + r) * 2 * dim + d];
              v[r][d] = src[(k * n_r + r) * 2 * dim + dim + d];
            }
        series.add_sample(sample_times[k], u, v);
      }
    return series;
  }

  template class SPHSolver<2>;
  template class SPHSolver<3>;
} // namespace elastosph
