// The SPH solver's integrators on an exact solution of the semi-discrete
// system: an eigenmode u(t) = cos(omega t) phi of a free 2D box. Leapfrog
// is second order, the fourth-order (modified-equation) integrator fourth
// order in u and, with its corrected v^n, in v; its stability bound is
// sqrt(3) times leapfrog's and sharp.
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/sph_solver.h>

#include "sph_test_tools.h"
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>

using namespace elastosph;

namespace
{
  struct ModeErrors
  {
    double u = 0, v = 0, bound = 0;
    /// Largest eigenvalue of -L / rho from the dense matrix.
    double lambda_max = 0;
  };

  // Max errors of u^N and v^{N-1} against the mode after N steps to T.
  ModeErrors
  mode_errors(const Integrator integrator, const unsigned int steps)
  {
    Scene scene = elastosph_test::free_box(
      2,
      8,
      " set Scheme = summation by parts\n set Summation by parts order = 4\n",
      0.5);
    const double T             = 2.0;
    scene.time.integrator      = integrator;
    scene.time.end_time        = T;
    scene.time.time_step       = T / steps;
    scene.time.force_time_step = true;
    const Domain<2> domain(scene);
    SPHSolver<2>    solver(scene, domain);
    const auto     &disc = solver.discretization();
    const auto     &V    = disc.volume();
    const double    rho  = scene.material.density;
    // The 30th mode of -L / rho (symmetric in the volume inner product).
    const Eigen::MatrixXd S =
      elastosph_test::volume_scaled_dense<2>(assemble_operator(
                                               solver.spatial_operator()),
                                             V,
                                             rho);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
    const unsigned int                                   mode = 30;
    const double        omega = std::sqrt(eig.eigenvalues()[mode]);
    std::vector<double> phi(S.rows());
    for (unsigned int i = 0; i < phi.size(); ++i)
      phi[i] = eig.eigenvectors()(i, mode) / std::sqrt(V[i / 2]);
    const double        dt = solver.time_step();
    std::vector<double> v0(phi.size());
    for (unsigned int i = 0; i < phi.size(); ++i)
      v0[i] = (1 - std::cos(omega * dt)) / dt * phi[i]; // (u^0 - u^-1) / dt
    solver.set_state(phi, v0);
    for (unsigned int s = 0; s < steps; ++s)
      solver.advance();
    ModeErrors   e;
    const double t_v = (steps - 1) * dt; // v^n of the last advance
    for (unsigned int i = 0; i < phi.size(); ++i)
      {
        e.u = std::max(e.u,
                       std::abs(solver.displacement()[i] -
                                std::cos(omega * T) * phi[i]));
        e.v = std::max(e.v,
                       std::abs(solver.velocity()[i] +
                                omega * std::sin(omega * t_v) * phi[i]));
      }
    e.bound      = solver.time_step_bound();
    e.lambda_max = eig.eigenvalues().maxCoeff();
    return e;
  }
} // namespace

TEST(TimeIntegration, LeapfrogSecondAndModifiedEquationFourthOrder)
{
  // omega = 3.43, dt = 0.025 and 0.0125 (v reaches its asymptotic ratio
  // 16 only slowly: 8.3, 13, 14.7 from dt = 0.05 on).
  const ModeErrors l1 = mode_errors(Integrator::leapfrog, 80),
                   l2 = mode_errors(Integrator::leapfrog, 160),
                   f1 = mode_errors(Integrator::fourth_order, 80),
                   f2 = mode_errors(Integrator::fourth_order, 160);
  std::cout << "[measured] leapfrog u error " << l1.u << " -> " << l2.u
            << " (ratio " << l1.u / l2.u << "), v " << l1.v << " -> " << l2.v
            << "; fourth order u " << f1.u << " -> " << f2.u << " (ratio "
            << f1.u / f2.u << "), v " << f1.v << " -> " << f2.v << " (ratio "
            << f1.v / f2.v << ")\n";
  EXPECT_NEAR(l1.u / l2.u, 4.0, 0.5);
  EXPECT_NEAR(l1.v / l2.v, 4.0, 0.5);
  EXPECT_NEAR(f1.u / f2.u, 16.0, 2.5);
  EXPECT_GT(f1.v / f2.v, 11.0);
  // Fourth order is also far more accurate at the same step.
  EXPECT_LT(f1.u, l1.u / 20);
  // The bounds against the dense spectrum: 2 / sqrt(lambda_max) and
  // 2 sqrt(3) / sqrt(lambda_max), up to the solver's Lanczos estimate
  // (within 1 % of lambda_max).
  EXPECT_NEAR(l1.bound, 2 / std::sqrt(l1.lambda_max), 0.01 * l1.bound);
  EXPECT_NEAR(f1.bound,
              2 * std::sqrt(3.0) / std::sqrt(f1.lambda_max),
              0.01 * f1.bound);
}

TEST(TimeIntegration, FourthOrderBoundIsSharp)
{
  // A free box from a random displacement at 0.95 and 1.05 of the
  // fourth-order bound: bounded over 2000 steps, then growing (within 200
  // steps, before the growing mode overflows).
  Scene scene = elastosph_test::free_box(
    2,
    8,
    " set Scheme = summation by parts\n set Summation by parts order = 4\n",
    0.5);
  scene.time.integrator = Integrator::fourth_order;
  const Domain<2> probe_domain(scene);
  const double    bound = SPHSolver<2>(scene, probe_domain).time_step_bound();
  for (const double fraction : {0.95, 1.05})
    {
      const unsigned int steps = fraction < 1 ? 2000 : 200;
      Scene              s     = scene;
      s.time.time_step         = fraction * bound;
      s.time.end_time          = steps * s.time.time_step;
      s.time.force_time_step   = true;
      const Domain<2>     domain(s);
      SPHSolver<2>        solver(s, domain);
      std::vector<double> u(solver.displacement().size());
      for (unsigned int i = 0; i < u.size(); ++i)
        u[i] = 1e-3 * std::sin(1.7 * i + 0.3);
      solver.set_state(u, std::vector<double>(u.size(), 0.0));
      double norm0 = 0, norm = 0;
      for (const double x : u)
        norm0 = std::max(norm0, std::abs(x));
      for (unsigned int step = 0; step < steps; ++step)
        solver.advance();
      for (const double x : solver.displacement())
        norm = std::max(norm, std::abs(x));
      std::cout << "[measured] fourth order at " << fraction
                << " of the bound: max |u| ratio " << norm / norm0 << " after "
                << steps << " steps\n";
      // Below the bound the modes only exchange amplitude (measured 3.7).
      if (fraction < 1)
        EXPECT_LT(norm / norm0, 10.0);
      else
        EXPECT_GT(norm / norm0, 1e3);
    }
}
