#include <elastosph/sph/sbp_derivative.h>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace elastosph
{
  InteriorStencil
  interior_stencil(const BandRows &B)
  {
    const unsigned int N    = B.row_first.size();
    const unsigned int r0   = N / 2;
    const auto         same = [&](const unsigned int r) {
      if (B.width(r) != B.width(r0) ||
          int(B.first(r)) - int(r) != int(B.first(r0)) - int(r0))
        return false;
      for (unsigned int k = 0; k < B.width(r); ++k)
        if (B.values(r)[k] != B.values(r0)[k])
          return false;
      return true;
    };
    InteriorStencil S;
    S.width  = B.width(r0);
    S.offset = int(B.first(r0)) - int(r0);
    S.values = B.values(r0);
    S.lo     = r0;
    S.hi     = r0 + 1;
    while (S.lo > 0 && same(S.lo - 1))
      --S.lo;
    while (S.hi < N && same(S.hi))
      ++S.hi;
    return S;
  }

  namespace
  {
    // The data of one closure: the interior central difference (offsets
    // 1..p, antisymmetric), the m closure rows, their accuracy (degree tau
    // exact), the pinned norm weights (row, h / s) and closure entries
    // (row, column, Q), and the narrow-stencil terms (difference order,
    // weight).
    struct ClosureData
    {
      std::vector<double>                                         interior;
      unsigned int                                                m, tau;
      std::vector<std::pair<unsigned int, double>>                norm_pins;
      std::vector<std::tuple<unsigned int, unsigned int, double>> entry_pins;
      std::vector<std::pair<unsigned int, double>>                narrow;
    };

    std::vector<std::pair<unsigned int, double>>
    all_rows(const std::vector<double> &h)
    {
      std::vector<std::pair<unsigned int, double>> pins;
      for (unsigned int r = 0; r < h.size(); ++r)
        pins.emplace_back(r, h[r]);
      return pins;
    }

    ClosureData
    closure_data(const unsigned int order, const SBPClosure kind)
    {
      if (order == 4)
        return {{2. / 3, -1. / 12},
                4,
                2,
                all_rows({17. / 48, 59. / 48, 43. / 48, 49. / 48}),
                {},
                {{3, 1. / 18}, {4, 1. / 144}}};
      if (order != 6)
        throw std::invalid_argument("The summation-by-parts order must be 4 "
                                    "or 6 (got " +
                                    std::to_string(order) + ")");
      const std::vector<double> interior{3. / 4, -3. / 20, 1. / 60};
      const std::vector<std::pair<unsigned int, double>> narrow{{4, 1. / 80},
                                                                {5, 1. / 600},
                                                                {6, 1. / 3600}};
      if (kind == SBPClosure::highest_order)
        return {interior,
                6,
                3,
                all_rows({13649. / 43200,
                          12013. / 8640,
                          2711. / 4320,
                          5359. / 4320,
                          7877. / 8640,
                          43801. / 43200}),
                {},
                narrow};
      // Boundary accuracy 2 leaves five free parameters (two norm weights,
      // three entries of the 6 x 6 block), chosen to minimise the phase
      // error of the discrete Rayleigh wave at 4-12 particles per
      // wavelength (scripts/sbp_rayleigh.py --optimise; doc/theory.md,
      // section 4).
      return {interior,
              6,
              2,
              {{2, 0.380162}, {3, 1.334826}},
              {{1, 2, 0.198}, {1, 3, 0.525157}, {2, 3, 0.241903}},
              narrow};
    }

    // The closure Q_b (m rows, m + p columns, unit spacing) of D = H^{-1} Q
    // and the norm weights of its rows: the minimum-norm solution of
    // Q + Q^T = diag(-1, 0, ...) where it meets the interior rows, the
    // accuracy conditions Q x^k = H k x^{k-1}, k <= tau, on the closure
    // rows (linear in Q and H together) and the pins. Order 4: unique
    // (Strand's operator); order 6 with Strand's norm: one free parameter,
    // which barely moves the operator (its spectral radius changes by
    // 0.05 % over [-0.3, 0.3]); order 6 optimised: unique.
    std::pair<Eigen::MatrixXd, std::vector<double>>
    closure(const ClosureData &o)
    {
      const unsigned int m = o.m, p = o.interior.size(), nc = m + p,
                         nq = m * nc, n_unknowns = nq + m;
      const auto interior_q = [&](const int r, const int c) {
        const int d = c - r;
        return d == 0 || std::abs(d) > int(p)
                 ? 0.0
                 : (d > 0 ? 1 : -1) * o.interior[std::abs(d) - 1];
      };
      std::vector<Eigen::VectorXd> rows;
      std::vector<double>          rhs;
      const auto                   new_row = [&](const double b) {
        rows.push_back(Eigen::VectorXd::Zero(n_unknowns));
        rhs.push_back(b);
        return rows.size() - 1;
      };
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int c = 0; c < nc; ++c)
          {
            const auto i = new_row((r == 0 && c == 0) ? -1.0 : 0.0);
            rows[i][r * nc + c] += 1;
            if (c < m)
              rows[i][c * nc + r] += 1;
            else
              rhs[i] -= interior_q(c, r);
          }
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int k = 0; k <= o.tau; ++k)
          {
            const auto i = new_row(0.0);
            for (unsigned int c = 0; c < nc; ++c)
              rows[i][r * nc + c] = std::pow(double(c), k);
            if (k > 0)
              rows[i][nq + r] = -double(k) * std::pow(double(r), k - 1);
          }
      for (const auto &[r, h] : o.norm_pins)
        rows[new_row(h)][nq + r] = 1;
      for (const auto &[r, c, q] : o.entry_pins)
        rows[new_row(q)][r * nc + c] = 1;
      Eigen::MatrixXd A(rows.size(), n_unknowns);
      Eigen::VectorXd b(rows.size());
      for (unsigned int i = 0; i < rows.size(); ++i)
        {
          A.row(i) = rows[i].transpose();
          b[i]     = rhs[i];
        }
      const Eigen::VectorXd x =
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(A).solve(b);
      if ((A * x - b).norm() > 1e-10)
        throw std::logic_error("summation-by-parts closure: the order "
                               "conditions have no solution");
      Eigen::MatrixXd Q(m, nc);
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int c = 0; c < nc; ++c)
          Q(r, c) = x[r * nc + c];
      std::vector<double> h(m);
      for (unsigned int r = 0; r < m; ++r)
        {
          h[r] = x[nq + r];
          if (!(h[r] > 0))
            throw std::logic_error("summation-by-parts closure: a norm "
                                   "weight is not positive");
        }
      return {Q, h};
    }
  } // namespace

  unsigned int
  SBPDerivative::minimum_spacings(const unsigned int order)
  {
    // The closures at both ends may not overlap, and the columns of one
    // closure beyond its rows must be interior rows (order 4: the last
    // closure row already is one).
    return order == 4 ? 8 : 14;
  }

  SBPDerivative::SBPDerivative(const unsigned int              n,
                               const double                    s,
                               const unsigned int              order,
                               const std::array<SBPClosure, 2> ends)
  {
    const ClosureData lower = closure_data(order, ends[0]),
                      upper = closure_data(order, ends[1]);
    if (n < minimum_spacings(order) || !(s > 0))
      throw std::invalid_argument(
        "The summation-by-parts operator of order " + std::to_string(order) +
        " needs at least " + std::to_string(minimum_spacings(order)) +
        " spacings per side (got " + std::to_string(n) + ")");
    const unsigned int N = n + 1, m = lower.m, p = lower.interior.size();
    Eigen::MatrixXd    D = Eigen::MatrixXd::Zero(N, N);
    for (unsigned int r = m; r + m <= n; ++r)
      for (unsigned int k = 1; k <= p; ++k)
        {
          D(r, r + k) = lower.interior[k - 1] / s;
          D(r, r - k) = -lower.interior[k - 1] / s;
        }
    norm.assign(N, s);
    // The upper end is the lower closure of the mirrored line.
    for (const bool at_upper : {false, true})
      {
        auto [Q, h] = closure(at_upper ? upper : lower);
        // Round-off zeros of the solve would widen the band rows.
        Q = Q.unaryExpr(
          [](const double v) { return std::abs(v) < 1e-13 ? 0.0 : v; });
        for (unsigned int r = 0; r < m; ++r)
          {
            const unsigned int i = at_upper ? n - r : r;
            norm[i]              = h[r] * s;
            for (unsigned int c = 0; c < Q.cols(); ++c)
              D(i, at_upper ? n - c : c) =
                (at_upper ? -1 : 1) * Q(r, c) / (h[r] * s);
          }
      }
    // Band rows (without the zeros at the ends of each row).
    const auto compress = [N](const Eigen::MatrixXd &M) {
      BandRows rows;
      for (unsigned int r = 0; r < N; ++r)
        {
          unsigned int lo = N, hi = 0;
          for (unsigned int c = 0; c < N; ++c)
            if (M(r, c) != 0)
              {
                lo = std::min(lo, c);
                hi = c;
              }
          rows.row_first.push_back(lo);
          for (unsigned int c = lo; c <= hi; ++c)
            rows.entries.push_back(M(r, c));
          rows.row_start.push_back(rows.entries.size());
        }
      return rows;
    };
    derivative            = compress(D);
    derivative_transposed = compress(D.transpose());

    // The narrow-stencil correction: every difference of the orders the
    // interior needs that fits on the line, weighted by s.
    Eigen::MatrixXd narrow = Eigen::MatrixXd::Zero(N, N);
    for (const auto &[q, weight] : lower.narrow)
      {
        Eigen::VectorXd d(q + 1); // (-1)^(q-k) binomial(q, k)
        d[0] = q % 2 ? -1 : 1;
        for (unsigned int k = 1; k <= q; ++k)
          d[k] = -d[k - 1] * double(q - k + 1) / k;
        for (unsigned int r = 0; r + q < N; ++r)
          narrow.block(r, r, q + 1, q + 1) += weight / s * d * d.transpose();
      }
    const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(norm.data(), N);
    narrow_correction       = compress(w.cwiseInverse().asDiagonal() * narrow);
  }
} // namespace elastosph
