#include <elastosph/sph/sbp_derivative.h>

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>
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
    // The data of one order: the interior central difference (offsets 1..p,
    // antisymmetric), the diagonal norm of the closure rows (Strand 1994)
    // and the narrow-stencil terms (difference order, weight).
    struct OrderData
    {
      std::vector<double>                          interior;
      std::vector<double>                          norm;
      std::vector<std::pair<unsigned int, double>> narrow;
    };

    OrderData
    order_data(const unsigned int order)
    {
      if (order == 4)
        return {{2. / 3, -1. / 12},
                {17. / 48, 59. / 48, 43. / 48, 49. / 48},
                {{3, 1. / 18}, {4, 1. / 144}}};
      if (order == 6)
        return {{3. / 4, -3. / 20, 1. / 60},
                {13649. / 43200,
                 12013. / 8640,
                 2711. / 4320,
                 5359. / 4320,
                 7877. / 8640,
                 43801. / 43200},
                {{4, 1. / 80}, {5, 1. / 600}, {6, 1. / 3600}}};
      throw std::invalid_argument("The summation-by-parts order must be 4 or "
                                  "6 (got " +
                                  std::to_string(order) + ")");
    }

    // The closure Q_b (m rows, m + p columns, unit spacing) of D = H^{-1} Q:
    // the minimum-norm solution of Q + Q^T = diag(-1, 0, ...) where it meets
    // the interior rows and of the accuracy conditions Q x^k = H k x^{k-1},
    // k <= order / 2, on the closure rows. For order 4 the solution is
    // unique (Strand's operator); for order 6 it has one free parameter,
    // which barely moves the operator (its spectral radius changes by
    // 0.05 % over [-0.3, 0.3]).
    Eigen::MatrixXd
    closure(const OrderData &o, const unsigned int order)
    {
      const unsigned int m = o.norm.size(), p = o.interior.size(), nc = m + p,
                         n_unknowns = m * nc;
      const auto interior_q         = [&](const int r, const int c) {
        const int d = c - r;
        return d == 0 || std::abs(d) > int(p)
                         ? 0.0
                         : (d > 0 ? 1 : -1) * o.interior[std::abs(d) - 1];
      };
      std::vector<Eigen::VectorXd> rows;
      std::vector<double>          rhs;
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int c = 0; c < nc; ++c)
          {
            Eigen::VectorXd a = Eigen::VectorXd::Zero(n_unknowns);
            double          b = (r == 0 && c == 0) ? -1.0 : 0.0;
            a[r * nc + c] += 1;
            if (c < m)
              a[c * nc + r] += 1;
            else
              b -= interior_q(c, r);
            rows.push_back(a);
            rhs.push_back(b);
          }
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int k = 0; k <= order / 2; ++k)
          {
            Eigen::VectorXd a(n_unknowns);
            a.setZero();
            for (unsigned int c = 0; c < nc; ++c)
              a[r * nc + c] = std::pow(double(c), k);
            rows.push_back(a);
            rhs.push_back(k == 0 ? 0.0
                                 : o.norm[r] * k * std::pow(double(r), k - 1));
          }
      Eigen::MatrixXd A(rows.size(), n_unknowns);
      Eigen::VectorXd b(rows.size());
      for (unsigned int i = 0; i < rows.size(); ++i)
        {
          A.row(i) = rows[i].transpose();
          b[i]     = rhs[i];
        }
      const Eigen::VectorXd q =
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(A).solve(b);
      if ((A * q - b).norm() > 1e-10)
        throw std::logic_error("summation-by-parts closure: the order "
                               "conditions have no solution");
      Eigen::MatrixXd Q(m, nc);
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int c = 0; c < nc; ++c)
          Q(r, c) = q[r * nc + c];
      return Q;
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

  SBPDerivative::SBPDerivative(const unsigned int n,
                               const double       s,
                               const unsigned int order)
  {
    const OrderData o = order_data(order);
    if (n < minimum_spacings(order) || !(s > 0))
      throw std::invalid_argument(
        "The summation-by-parts operator of order " + std::to_string(order) +
        " needs at least " + std::to_string(minimum_spacings(order)) +
        " spacings per side (got " + std::to_string(n) + ")");
    const unsigned int N = n + 1, m = o.norm.size(), p = o.interior.size();
    // Round-off zeros of the solve would widen the band rows.
    const Eigen::MatrixXd Qb = closure(o, order).unaryExpr(
      [](const double v) { return std::abs(v) < 1e-13 ? 0.0 : v; });
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(N, N);
    for (unsigned int r = m; r + m <= n; ++r)
      for (unsigned int k = 1; k <= p; ++k)
        {
          D(r, r + k) = o.interior[k - 1] / s;
          D(r, r - k) = -o.interior[k - 1] / s;
        }
    norm.assign(N, s);
    for (unsigned int r = 0; r < m; ++r)
      {
        norm[r] = norm[n - r] = o.norm[r] * s;
        for (unsigned int c = 0; c < Qb.cols(); ++c)
          {
            D(r, c)         = Qb(r, c) / (o.norm[r] * s);
            D(n - r, n - c) = -Qb(r, c) / (o.norm[r] * s);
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
    for (const auto &[q, weight] : o.narrow)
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
