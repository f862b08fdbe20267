#ifndef elastosph_sph_sbp_derivative_h
#define elastosph_sph_sbp_derivative_h

#include <vector>

namespace elastosph
{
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

    /// Row i of D: columns [first(i), first(i) + width(i)) with values(i).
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

    /// Column j of D (rows [tfirst(j), tfirst(j) + twidth(j)), values),
    /// for the transposed application D^T in the force pass.
    unsigned int
    tfirst(const unsigned int j) const
    {
      return col_first[j];
    }
    unsigned int
    twidth(const unsigned int j) const
    {
      return col_start[j + 1] - col_start[j];
    }
    const double *
    tvalues(const unsigned int j) const
    {
      return tentries.data() + col_start[j];
    }

    /**
     * The residual R of the least-squares quadratic fit through the 5
     * points nearest to i (window shifted inwards at the ends), at i: zero
     * on quadratics, 3/35 times the fourth difference in the interior. Row
     * i: columns [rfirst(i), rfirst(i) + rwidth(i)); column j of R (for
     * R^T): rows [rtfirst(j), rtfirst(j) + rtwidth(j)).
     */
    unsigned int
    rfirst(const unsigned int i) const
    {
      return r_first[i];
    }
    unsigned int
    rwidth(const unsigned int i) const
    {
      return r_start[i + 1] - r_start[i];
    }
    const double *
    rvalues(const unsigned int i) const
    {
      return r_entries.data() + r_start[i];
    }
    unsigned int
    rtfirst(const unsigned int j) const
    {
      return rt_first[j];
    }
    unsigned int
    rtwidth(const unsigned int j) const
    {
      return rt_start[j + 1] - rt_start[j];
    }
    const double *
    rtvalues(const unsigned int j) const
    {
      return rt_entries.data() + rt_start[j];
    }

  private:
    std::vector<double>       norm;
    std::vector<unsigned int> row_first, row_start;
    std::vector<double>       entries;
    std::vector<unsigned int> col_first, col_start;
    std::vector<double>       tentries;
    std::vector<unsigned int> r_first, r_start, rt_first, rt_start;
    std::vector<double>       r_entries, rt_entries;
  };
} // namespace elastosph

#endif
