#include <elastosph/sph/sbp_derivative.h>

#include <Eigen/Dense>

#include <stdexcept>
#include <string>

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

  SBPDerivative::SBPDerivative(const unsigned int n, const double s)
  {
    if (n < 8 || !(s > 0))
      throw std::invalid_argument(
        "The summation-by-parts operator needs at least 8 spacings per side "
        "(got " +
        std::to_string(n) + ")");
    const unsigned int N = n + 1;
    // Boundary closure of the (2,4) operator: rows 0..3, columns 0..5.
    static const double closure[4][6] = {
      {-24. / 17, 59. / 34, -4. / 17, -3. / 34, 0, 0},
      {-1. / 2, 0, 1. / 2, 0, 0, 0},
      {4. / 43, -59. / 86, 0, 59. / 86, -4. / 43, 0},
      {3. / 98, 0, -59. / 98, 0, 32. / 49, -4. / 49}};
    static const double h[4] = {17. / 48, 59. / 48, 43. / 48, 49. / 48};
    Eigen::MatrixXd     D    = Eigen::MatrixXd::Zero(N, N);
    for (unsigned int r = 0; r < 4; ++r)
      for (unsigned int c = 0; c < 6; ++c)
        {
          D(r, c)         = closure[r][c] / s;
          D(n - r, n - c) = -closure[r][c] / s;
        }
    for (unsigned int r = 4; r + 4 <= n; ++r)
      {
        D(r, r - 2) = 1. / (12 * s);
        D(r, r - 1) = -2. / (3 * s);
        D(r, r + 1) = 2. / (3 * s);
        D(r, r + 2) = -1. / (12 * s);
      }
    norm.assign(N, s);
    for (unsigned int k = 0; k < 4; ++k)
      norm[k] = norm[n - k] = h[k] * s;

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

    // The narrow-stencil correction: every third and fourth difference
    // that fits on the line, weighted by s.
    Eigen::MatrixXd     narrow = Eigen::MatrixXd::Zero(N, N);
    static const double d3[4] = {-1, 3, -3, 1}, d4[5] = {1, -4, 6, -4, 1};
    for (unsigned int r = 0; r + 3 < N; ++r)
      for (unsigned int a = 0; a < 4; ++a)
        for (unsigned int b = 0; b < 4; ++b)
          narrow(r + a, r + b) += d3[a] * d3[b] / (18 * s);
    for (unsigned int r = 0; r + 4 < N; ++r)
      for (unsigned int a = 0; a < 5; ++a)
        for (unsigned int b = 0; b < 5; ++b)
          narrow(r + a, r + b) += d4[a] * d4[b] / (144 * s);
    const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(norm.data(), N);
    narrow_correction       = compress(w.cwiseInverse().asDiagonal() * narrow);
  }
} // namespace elastosph
