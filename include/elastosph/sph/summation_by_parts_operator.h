#ifndef elastosph_sph_summation_by_parts_operator_h
#define elastosph_sph_summation_by_parts_operator_h

#include <elastosph/base/material.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_operator.h>

#include <algorithm>
#include <array>
#include <vector>

namespace elastosph
{
  template <int dim>
  class SPHDiscretization;
  template <int dim>
  class ParticleSet;

  /**
   * The project's default scheme (Scheme = summation by parts,
   * doc/theory.md section 4): the elastic energy
   *   E(u) = 1/2 sum_a H_a eps_a : C : eps_a,   (grad u)_a = sum_j (D_j u)_a,
   * with D_j the (2,4) or (3,6) summation-by-parts derivative (SBPDerivative)
   * along the lattice lines of axis j and H = H_x H_y (H_z) its norm, so that
   *   rho u_tt = L u = -H^{-1} D^T H C D u - sum_ij C_ijij G_j u_i
   *              + nodal tractions.
   * Because H D_j = Q_j with Q_j + Q_j^T the face quadrature of the norm,
   * L is symmetric in the H inner product, negative semidefinite (no
   * growing mode by construction), and exact for every quadratic
   * displacement at every particle: (L u)_a = div sigma - (w_a / H_a)
   * sigma n_a, w_a the face weight that also carries the loads. G_j is the
   * narrow-stencil correction along axis j (SBPDerivative; zero on
   * quadratics, symmetric semidefinite in the norm): with it the interior
   * second derivatives are the compact fourth-order ones instead of the
   * wide D^T D, which cannot see odd-even modes and is slower at 4-6
   * particles per wavelength.
   *
   * Needs the box lattice (Geometry/Shape = box, Particle jitter = 0, at
   * least 8 (order 4) or 14 (order 6) spacings per side). Matrix-free: two
   * passes along lattice lines (the same-axis terms C_ijij (D_j^T H D_j +
   * H G_j) u_i as one compact band per axis in the second); no neighbour
   * lists.
   */
  template <int dim>
  class SummationByPartsOperator : public SPHOperator<dim>
  {
  public:
    SummationByPartsOperator(const SPHDiscretization<dim> &discretization,
                             const Material               &material);
    // x_line's interior stencils point into its own band rows.
    SummationByPartsOperator(const SummationByPartsOperator &) = delete;
    SummationByPartsOperator &
    operator=(const SummationByPartsOperator &) = delete;

    /**
     * Cells per axis of the box lattice of @p particles (generator order, x
     * fastest); throws InputError naming the requirement when the particles
     * are not such a lattice or a side has fewer spacings than the closures
     * of @p order need (SBPDerivative::minimum_spacings).
     */
    static std::array<unsigned int, dim>
    lattice_shape(const ParticleSet<dim> &particles, unsigned int order);

    void
    vmult(std::vector<double>       &dst,
          const std::vector<double> &src) const override;

    unsigned int
    n_particles() const override
    {
      return n;
    }
    /// The exact coupling pattern, built on first use (the time stepping
    /// does not need it; the filter, deconvolution and analysis do).
    const std::vector<unsigned int> &
    row_start() const override
    {
      build_pattern();
      return starts;
    }
    const std::vector<unsigned int> &
    col() const override
    {
      build_pattern();
      return cols;
    }
    /// L = -H^-1 (D^T H C D + H K), symmetric in H = the volumes.
    bool
    volume_symmetric() const override
    {
      return true;
    }

    std::size_t
    memory_consumption() const override;

  private:
    unsigned int                  n;
    std::array<unsigned int, dim> cells, stride;
    std::vector<SBPDerivative>    derivative; ///< one per axis
    double                        lambda, mu;
    /// H^{-1} and H (the particle volumes) per particle.
    std::vector<double>               inverse_norm, norm;
    mutable std::vector<unsigned int> starts, cols;
    /**
     * Per axis j the band matrices K_j = C_ijij (W_j^{-1} D_j^T W_j D_j +
     * G_j) along the axis' lines (W_j the norm weights of the line, G_j the
     * narrow-stencil correction): the same-axis part of the operator, whose
     * interior rows are the compact 7-point (order 6) second difference;
     * the first pass leaves these terms out of P. [2 j] for the component
     * i = j, [2 j + 1] for the others.
     */
    std::vector<BandRows> axis_stiffness;
    /**
     * A band matrix along x split for speed: the interior as one translated
     * stencil and the closure rows at each end as a dense block (rows
     * [row0, row0 + n_rows) times columns [col0, col0 + n_cols), stored
     * column by column with rows padded to a multiple of 8), applied as
     * vectorised column updates instead of scalar dot products.
     */
    struct XLine
    {
      struct EndBlock
      {
        static constexpr unsigned int max_rows = 64;
        unsigned int                  row0 = 0, n_rows = 0, padded = 0;
        unsigned int                  col0 = 0, n_cols = 0;
        std::vector<double>           columns;
      };
      InteriorStencil interior;
      EndBlock        left, right;
    };
    /// Along x: D_0, D_0^T, axis_stiffness[0], [1].
    std::array<XLine, 4> x_line;
    /**
     * A band matrix along y or z in tiles of up to four consecutive rows,
     * each a dense rows x width block (row-major, zeros where a row does not
     * reach), applied to a tile's output lines at once: every source line
     * loaded feeds up to four outputs instead of one.
     */
    struct LineTiles
    {
      static constexpr unsigned int rows_per_tile = 4;
      unsigned int                  n_rows        = 0;
      std::vector<unsigned int>     first, width, start; ///< per tile
      std::vector<double>           coefficients;
      unsigned int
      n_tiles() const
      {
        return first.size();
      }
      unsigned int
      rows(const unsigned int t) const
      {
        return std::min(rows_per_tile, n_rows - t * rows_per_tile);
      }
    };
    /// Per axis j > 0: [4 j] D_j, [4 j + 1] D_j^T, [4 j + 2] and [4 j + 3]
    /// axis_stiffness[2 j] and [2 j + 1] (entries for j = 0 unused).
    std::vector<LineTiles> tiles;
    /// The widest row of any band matrix or tile above (source lines per
    /// output).
    unsigned int max_band_width = 0;
    /// dst = -H^{-1} sum_j D_j^T P_.j - sum_j K_j u, P and U component-major
    /// (P[(i dim + j) n + a], U[i n + a]); P = H sigma without the
    /// same-axis terms that K applies. Called inside vmult()'s parallel
    /// region.
    void
    apply_transposed(std::vector<double> &dst,
                     const double        *P,
                     const double        *U) const;
    void
    build_pattern() const;
    /**
     * Inside a parallel region: body(tile) for every tile of lines (up to
     * LineTiles::rows_per_tile lines along y and along z), the tiles shared
     * among the threads.
     */
    template <typename Body>
    void
    for_tiles(const Body &body) const;
    /// Scratch, component-major: H sigma_ij, and the copy of u.
    mutable std::vector<double> scratch, component_major;
  };
} // namespace elastosph

#endif
