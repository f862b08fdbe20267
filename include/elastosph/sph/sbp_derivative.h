#ifndef elastosph_sph_sbp_derivative_h
#define elastosph_sph_sbp_derivative_h

#include <vector>

namespace elastosph
{
  /**
   * A banded matrix stored by rows without the zeros at the ends of each
   * row: row i holds columns [first(i), first(i) + width(i)).
   */
  struct BandRows
  {
    std::vector<unsigned int> row_first, row_start{0};
    std::vector<double>       entries;

    unsigned int
    first(const unsigned int i) const
    {
      return row_first[i];
    }
    unsigned int
    width(const unsigned int i) const
    {
      return row_start[i + 1] - row_start[i];
    }
    const double *
    values(const unsigned int i) const
    {
      return entries.data() + row_start[i];
    }
  };

  /**
   * The rows of a BandRows that are one translated stencil (the interior of
   * an SBP operator): rows [lo, hi) have the columns r + offset + k, k <
   * width, with the values of the middle row.
   */
  struct InteriorStencil
  {
    unsigned int  lo = 0, hi = 0, width = 0;
    int           offset = 0;
    const double *values = nullptr;
  };

  /// The largest run of rows around the middle row of @p B that repeat it.
  InteriorStencil
  interior_stencil(const BandRows &B);

  /**
   * The first-derivative summation-by-parts operator of order (2, 4) or
   * (3, 6) on n + 1 equidistant points of spacing s (Strand 1994; Mattsson
   * and Nordstrom 2004): D = H^{-1} Q with a diagonal norm H and
   * Q + Q^T = diag(-1, 0, ..., 0, 1). Interior rows are the central
   * difference of order 4 (6), the m = 4 (6) boundary rows at each end are
   * exact for polynomials of degree 2 (3), and H integrates polynomials of
   * degree 3 (5) exactly; these properties make the project's default
   * scheme symmetric and exact for quadratic fields at once (doc/theory.md,
   * section 4). H is Strand's norm,
   *   order 4: s diag(17/48, 59/48, 43/48, 49/48, 1, ...),
   *   order 6: s diag(13649/43200, 12013/8640, 2711/4320, 5359/4320,
   *                   7877/8640, 43801/43200, 1, ...),
   * and the closure rows of Q are solved from the conditions above (unique
   * for order 4; the minimum-norm member of the one-parameter family for
   * order 6).
   */
  class SBPDerivative
  {
  public:
    /// Fewest spacings per side the closures of @p order fit on (8 or 14).
    static unsigned int
    minimum_spacings(unsigned int order);

    /// Throws std::invalid_argument for an order other than 4 or 6,
    /// n < minimum_spacings(order) or s <= 0.
    SBPDerivative(unsigned int n, double s, unsigned int order = 6);

    unsigned int
    n_points() const
    {
      return norm.size();
    }

    /// Norm (quadrature) weight of point i (a length).
    double
    weight(const unsigned int i) const
    {
      return norm[i];
    }

    /// D and its transpose (the rows of D^T are the columns of D, for the
    /// force pass).
    BandRows derivative, derivative_transposed;

    /**
     * The narrow-stencil correction G = W^{-1} N, W = diag(weight(i)),
     *   order 4: N = (1/s) sum_r [ |delta^3_r|^2 / 18 + |delta^4_r|^2 / 144 ],
     *   order 6: N = (1/s) sum_r [ |delta^4_r|^2 / 80 + |delta^5_r|^2 / 600
     *                              + |delta^6_r|^2 / 3600 ],
     * (|delta^q_r|^2 = (delta^q_r)^T delta^q_r) over every difference of
     * that order which fits on the line. In the interior D^T D + G is the
     * narrow (compact) second difference of the same order, whose symbol
     * 4 sigma + 4/3 sigma^2 (+ 32/45 sigma^3), sigma = sin^2(k s / 2), is the
     * Taylor polynomial of (k s)^2; D^T D alone (the wide stencil, blind to
     * the odd-even mode) lacks exactly the terms of N (doc/theory.md,
     * section 4). N is symmetric positive semidefinite and zero on quadratics
     * (order 6: cubics),
     * so adding it keeps the scheme symmetric, semidefinite and exact for
     * quadratic fields.
     */
    BandRows narrow_correction;

  private:
    std::vector<double> norm;
  };
} // namespace elastosph

#endif
