#ifndef elastosph_sph_sbp_derivative_h
#define elastosph_sph_sbp_derivative_h

#include <array>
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
   * Which closure of the order-6 operator (order 4 has one):
   * highest_order, boundary rows exact for cubics with Strand's norm; or
   * optimised, boundary rows exact for quadratics whose five free
   * parameters minimise the phase error of the discrete Rayleigh wave.
   */
  enum class SBPClosure
  {
    optimised,
    highest_order
  };

  /**
   * The first-derivative summation-by-parts operator of order (2, 4) or
   * (3, 6) on n + 1 equidistant points of spacing s (Strand 1994; Mattsson
   * and Nordstrom 2004): D = H^{-1} Q with a diagonal norm H and
   * Q + Q^T = diag(-1, 0, ..., 0, 1). Interior rows are the central
   * difference of order 4 (6); the m = 4 (6) boundary rows at each end are
   * exact for polynomials of degree tau and H integrates degree 2 tau - 1
   * exactly, tau = 2 (order 4), 3 (order 6, highest_order) or 2 (order 6,
   * optimised); these properties make the project's default scheme
   * symmetric and exact for quadratic fields at once (doc/theory.md,
   * section 4). The closure rows of Q and the norm weights of the closure
   * rows solve the SBP and accuracy conditions (linear in Q and H
   * together) with pinned values:
   *   order 4: Strand's norm s diag(17/48, 59/48, 43/48, 49/48, 1, ...),
   *            unique;
   *   order 6, highest_order: Strand's norm s diag(13649/43200,
   *            12013/8640, 2711/4320, 5359/4320, 7877/8640, 43801/43200,
   *            1, ...), the minimum-norm member of a one-parameter family;
   *   order 6, optimised: h_2, h_3, Q_12, Q_13, Q_23 pinned to the values
   *            of scripts/sbp_rayleigh.py --optimise, unique.
   */
  class SBPDerivative
  {
  public:
    /// Fewest spacings per side the closures of @p order fit on (8 or 14).
    static unsigned int
    minimum_spacings(unsigned int order);

    /// The closures at the lower and upper end may differ (both are SBP
    /// with their own norm weights). Throws std::invalid_argument for an
    /// order other than 4 or 6, n < minimum_spacings(order) or s <= 0.
    SBPDerivative(unsigned int              n,
                  double                    s,
                  unsigned int              order = 6,
                  std::array<SBPClosure, 2> ends  = {
                     {SBPClosure::optimised, SBPClosure::optimised}});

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
