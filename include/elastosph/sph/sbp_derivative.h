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
   * The first-derivative summation-by-parts operator of order (2, 4) on
   * n + 1 equidistant points of spacing s (Strand 1994; Mattsson and
   * Nordstrom 2004): D = H^{-1} Q with the diagonal norm
   * H = s diag(17/48, 59/48, 43/48, 49/48, 1, ..., 1, 49/48, ..., 17/48) and
   * Q + Q^T = diag(-1, 0, ..., 0, 1). Interior rows are the fourth-order
   * central difference (exact for polynomials of degree 4), the four
   * boundary rows at each end are exact for degree 2, and H integrates
   * polynomials of degree 3 exactly. These three properties make the
   * project's default scheme symmetric and exact for quadratic fields at
   * once (doc/theory.md, section 4). Needs n >= 8 so that the two closures
   * do not overlap.
   */
  class SBPDerivative
  {
  public:
    /// Throws std::invalid_argument for n < 8 or s <= 0.
    SBPDerivative(unsigned int n, double s);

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
     *   N = (1/s) sum_r [ (delta^3_r)^T delta^3_r / 18
     *                     + (delta^4_r)^T delta^4_r / 144 ]
     * over every third (centred at half points) and fourth difference that
     * fits on the line. In the interior D^T D + G is the fourth-order
     * narrow (5-point) second difference: its symbol is
     * (4 sigma + 4/3 sigma^2) / s^2, sigma = sin^2(k s / 2), where D^T D
     * alone loses 32/9 sigma^3 + 16/9 sigma^4 (the wide stencil, blind to
     * the odd-even mode). N is symmetric positive semidefinite and zero on
     * quadratics, so adding it keeps the scheme symmetric, semidefinite and
     * exact for quadratic fields.
     */
    BandRows narrow_correction;

  private:
    std::vector<double> norm;
  };
} // namespace elastosph

#endif
