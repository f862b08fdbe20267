#include <elastosph/base/huge_pages.h>
#include <elastosph/time/stable_time_step.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>

namespace elastosph
{
  namespace
  {
    std::vector<double>
    random_start(const unsigned int n)
    {
      std::mt19937                           rng(20261213);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      std::vector<double>                    x;
      assign_on_huge_pages(x, n);
      for (auto &v : x)
        v = u(rng);
      return x;
    }
  } // namespace

  double
  largest_eigenvalue(const LinearOperatorFunction &apply,
                     const unsigned int            n,
                     const unsigned int            iterations)
  {
    std::vector<double> x    = random_start(n), y(n);
    const auto          norm = [](const std::vector<double> &v) {
      double s = 0;
      for (const double e : v)
        s += e * e;
      return std::sqrt(s);
    };
    double estimate = 0;
    double nx       = norm(x);
    for (unsigned int it = 0; it < iterations; ++it)
      {
        for (auto &v : x)
          v /= nx;
        apply(y, x);
        const double ny = norm(y);
        if (!(ny > 0))
          return 0.0;
        estimate = ny;
        std::swap(x, y);
        nx = ny;
      }
    return estimate;
  }

  LanczosEstimate
  largest_eigenvalue_symmetric(const LinearOperatorFunction &apply,
                               const std::vector<double>    &w,
                               const double                  tolerance,
                               const unsigned int            max_iterations)
  {
    const std::size_t n = w.size();
    // The vector work runs on all threads, with reductions that do not
    // depend on their number: partial sums over fixed blocks, added in
    // block order (the time step, and with it every result of a run, stays
    // the same for any OMP_NUM_THREADS).
    constexpr std::size_t block    = 8192;
    const std::size_t     n_blocks = (n + block - 1) / block;
    std::vector<double>   partial(n_blocks);
    const auto            blocked_sum = [&](const auto &term) {
// clang-format off
#pragma omp parallel for schedule(static)
      // clang-format on
      for (std::size_t k = 0; k < n_blocks; ++k)
        {
          double            s  = 0;
          const std::size_t i1 = std::min(n, (k + 1) * block);
          for (std::size_t i = k * block; i < i1; ++i)
            s += term(i);
          partial[k] = s;
        }
      double s = 0;
      for (const double p : partial)
        s += p;
      return s;
    };
    const double *const wv  = w.data();
    const auto          dot = [&](const std::vector<double> &a,
                         const std::vector<double> &b) {
      const double *const av = a.data(), *const bv = b.data();
      return blocked_sum(
        [=](const std::size_t i) { return wv[i] * av[i] * bv[i]; });
    };
    std::vector<double> q = random_start(n), q_old, z;
    assign_on_huge_pages(q_old, n);
    assign_on_huge_pages(z, n);
    const double q_norm = std::sqrt(dot(q, q));
    for (auto &v : q)
      v /= q_norm;

    std::vector<double> alpha, beta;
    LanczosEstimate     result;
    const auto          ritz_pair = [&]() {
      // The tridiagonal T_m of the m steps so far: its largest eigenvalue
      // and the last component s_m of its eigenvector give the Ritz value
      // and the residual |beta_m s_m|.
      const auto            m = static_cast<Eigen::Index>(alpha.size());
      const Eigen::VectorXd diag =
        Eigen::Map<const Eigen::VectorXd>(alpha.data(), m);
      const Eigen::VectorXd sub =
        Eigen::Map<const Eigen::VectorXd>(beta.data(), m - 1);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
      es.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
      result.ritz = es.eigenvalues()(m - 1);
      result.residual = std::abs(beta.back() * es.eigenvectors()(m - 1, m - 1));
      result.iterations = m;
      result.value      = result.ritz + result.residual;
    };

    double beta_old = 0;
    for (unsigned int j = 0; j < std::max(max_iterations, 2u); ++j)
      {
        apply(z, q);
        const double a = dot(z, q);
        // z -= a q + beta q_old and |z|^2 in one pass.
        double *const       zv = z.data();
        const double *const qv = q.data(), *const pv = q_old.data();
        const double bo = beta_old;
        const double b =
          std::sqrt(std::max(blocked_sum([=](const std::size_t i) {
                               zv[i] -= a * qv[i] + bo * pv[i];
                               return wv[i] * zv[i] * zv[i];
                             }),
                             0.0));
        alpha.push_back(a);
        beta.push_back(b);
        // An invariant subspace: T_m's eigenvalues are exact.
        if (!(b > 1e-14 * std::abs(a)))
          break;
        // The small eigenproblem every few steps (cost m^3 against the
        // operator's n per step).
        if (alpha.size() >= 8 && alpha.size() % 4 == 0)
          {
            ritz_pair();
            if (result.residual <= tolerance * std::abs(result.ritz))
              return result;
          }
        std::swap(q_old, q);
        double *const       qn = q.data();
        const double *const zn = z.data();
// clang-format off
#pragma omp parallel for simd schedule(static)
        // clang-format on
        for (std::size_t i = 0; i < n; ++i)
          qn[i] = zn[i] / b;
        beta_old = b;
      }
    ritz_pair();
    return result;
  }
} // namespace elastosph
