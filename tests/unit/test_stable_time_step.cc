// The step-size eigenvalue estimates: power iteration (any operator) and
// Lanczos (operators self-adjoint in a weighted inner product), against
// dense eigensolvers.
#include <elastosph/sph/sph_operator.h>
#include <elastosph/time/stable_time_step.h>

#include "sph_test_tools.h"
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

using namespace elastosph;

namespace
{
  // A = W^-1 K: K the 1D stiffness of springs with random stiffnesses
  // (symmetric positive semidefinite), W random positive weights, so A is
  // self-adjoint in the W inner product but not symmetric.
  struct WeightedChain
  {
    std::vector<double> w, k;

    explicit WeightedChain(const unsigned int n)
      : w(n)
      , k(n - 1)
    {
      std::mt19937                           rng(3);
      std::uniform_real_distribution<double> dist(0.5, 2.0);
      for (auto &v : w)
        v = dist(rng);
      for (auto &v : k)
        v = dist(rng);
    }

    void
    apply(std::vector<double> &dst, const std::vector<double> &src) const
    {
      const std::size_t n = w.size();
      for (std::size_t i = 0; i < n; ++i)
        {
          double f = 0;
          if (i > 0)
            f += k[i - 1] * (src[i] - src[i - 1]);
          if (i + 1 < n)
            f += k[i] * (src[i] - src[i + 1]);
          dst[i] = f / w[i];
        }
    }

    // Eigenvalues of W^-1/2 K W^-1/2 (the same spectrum), dense.
    double
    exact_largest() const
    {
      const auto      n = static_cast<Eigen::Index>(w.size());
      Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
      for (Eigen::Index i = 0; i + 1 < n; ++i)
        {
          S(i, i) += k[i];
          S(i + 1, i + 1) += k[i];
          S(i, i + 1) -= k[i];
          S(i + 1, i) -= k[i];
        }
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j)
          S(i, j) /= std::sqrt(w[i] * w[j]);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(
        S,
        Eigen::EigenvaluesOnly);
      return es.eigenvalues()(n - 1);
    }
  };
} // namespace

TEST(StableTimeStep, LanczosBoundsTheLargestEigenvalueOfAWeightedOperator)
{
  for (const unsigned int n : {50u, 400u, 1500u})
    {
      const WeightedChain chain(n);
      const double        exact = chain.exact_largest();
      const auto          apply = [&chain](std::vector<double>       &dst,
                                  const std::vector<double> &src) {
        chain.apply(dst, src);
      };
      const auto   lanczos = largest_eigenvalue_symmetric(apply, chain.w);
      const double power   = largest_eigenvalue(apply, n);
      std::cout << "[measured] weighted chain n = " << n << ": exact " << exact
                << ", Lanczos " << lanczos.value << " (Ritz " << lanczos.ritz
                << ", residual " << lanczos.residual << ", "
                << lanczos.iterations << " steps), 200 power iterations "
                << power << "\n";
      // The Ritz value lies below the maximum, Ritz + residual above it,
      // within the tolerance 1e-2 (relative) of the Ritz value.
      EXPECT_LE(lanczos.ritz, exact * (1 + 1e-12));
      EXPECT_GE(lanczos.value, exact * (1 - 1e-12));
      EXPECT_LE(lanczos.value, exact * (1 + 1.01e-2));
      EXPECT_LE(lanczos.residual, 1e-2 * lanczos.ritz);
      // Converged, not stopped at the cap of 300 steps.
      EXPECT_LT(lanczos.iterations, 300u);
      // Power iteration approaches from below; in 200 iterations it gets
      // within 10 % of the maximum (measured above).
      EXPECT_LE(power, exact * (1 + 1e-12));
      EXPECT_GE(power, 0.9 * exact);
    }
}

TEST(StableTimeStep, LanczosIsExactOnAnInvariantSubspace)
{
  // Three distinct eigenvalues: the Krylov space is invariant after three
  // steps and the Ritz values are the eigenvalues.
  const std::vector<double> w{1.0, 2.0, 0.5, 1.5, 1.0, 3.0};
  const std::vector<double> lambda{4.0, 4.0, 1.0, 0.0, 1.0, 4.0};
  const auto                apply = [&](std::vector<double>       &dst,
                         const std::vector<double> &src) {
    for (std::size_t i = 0; i < src.size(); ++i)
      dst[i] = lambda[i] * src[i];
  };
  const auto r = largest_eigenvalue_symmetric(apply, w);
  EXPECT_NEAR(r.value, 4.0, 1e-12);
  EXPECT_LE(r.iterations, 4u);
}

TEST(StableTimeStep, SummationByPartsBoxAgainstDenseSpectrum)
{
  // -L / rho of the default scheme on a free 2D box: symmetric in the
  // volumes, so the solver's estimate is Lanczos; compared with the dense
  // spectrum of the assembled operator.
  const auto scene =
    elastosph_test::free_box(2, 14, " set Scheme = summation by parts\n", 0.5);
  const elastosph_test::OperatorSetup<2> s(scene);
  ASSERT_TRUE(s.op->volume_symmetric());
  const auto            M   = assemble_operator<2>(*s.op);
  const auto           &V   = s.disc->volume();
  const double          rho = scene.material.density;
  const unsigned int    n   = s.disc->n_particles() * 2;
  const Eigen::MatrixXd A   = elastosph_test::volume_scaled_dense<2>(M, V, rho);
  // Symmetric after the volume scaling: the premise of Lanczos.
  EXPECT_LT((A - A.transpose()).norm(), 1e-12 * A.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(
    0.5 * (A + A.transpose()),
    Eigen::EigenvaluesOnly);
  const double exact    = es.eigenvalues()(n - 1);
  const auto   step     = stable_step_eigenvalue(*s.op, V, rho);
  const double estimate = step.value;
  EXPECT_TRUE(step.lanczos);
  std::cout << "[measured] summation by parts, free 15^2 box: lambda_max "
            << exact << ", solver estimate " << estimate << " (relative "
            << (estimate - exact) / exact << ", " << step.applications
            << " applications)\n";
  EXPECT_GE(estimate, exact * (1 - 1e-9));
  EXPECT_LE(estimate, exact * (1 + 1.01e-2));
}

TEST(StableTimeStep, PowerIterationOnNonSymmetricSchemes)
{
  // The paper's and the consistent scheme's operators are not symmetric:
  // the solver's estimate is 200 power iterations, which for a non-normal
  // operator is not a bound from either side. The step 0.9 x 2 / sqrt(est)
  // stays below 2 / sqrt(|lambda|_max) while est >= 0.81 |lambda|_max;
  // measured against the dense spectrum of the assembled operator on free
  // 2D boxes of two sizes (the schemes' own growing boundary modes aside:
  // doc/stability.md).
  for (const std::string scheme : {"paper", "consistent"})
    for (const unsigned int cells : {12u, 20u})
      {
        const auto scene =
          elastosph_test::free_box(2,
                                   cells,
                                   " set Scheme = " + scheme + "\n",
                                   0.5);
        const elastosph_test::OperatorSetup<2> s(scene);
        ASSERT_FALSE(s.op->volume_symmetric()) << scheme;
        const auto            M   = assemble_operator<2>(*s.op);
        const auto           &V   = s.disc->volume();
        const double          rho = scene.material.density;
        const unsigned int    n   = s.disc->n_particles() * 2;
        const Eigen::MatrixXd A =
          elastosph_test::volume_scaled_dense<2>(M, V, rho);
        const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
        const double exact = es.eigenvalues().cwiseAbs().maxCoeff();
        const auto   step  = stable_step_eigenvalue(*s.op, V, rho);
        EXPECT_FALSE(step.lanczos);
        std::cout << "[measured] " << scheme << ", free " << cells + 1
                  << "^2 box (" << n << " unknowns): |lambda|_max " << exact
                  << ", power iteration " << step.value << " (ratio "
                  << step.value / exact << ")\n";
        EXPECT_GE(step.value, 0.81 * exact) << scheme;
        // Nor far above (|A x| / |x| <= |A|, loose for a non-normal A).
        EXPECT_LE(step.value, 1.5 * exact) << scheme;
      }
}
