#include <elastosph/base/exceptions.h>
#include <elastosph/base/huge_pages.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/summation_by_parts_operator.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace elastosph
{
  template <int dim>
  std::array<unsigned int, dim>
  SummationByPartsOperator<dim>::lattice_shape(const ParticleSet<dim> &ps,
                                               const unsigned int      order)
  {
    const unsigned int least = SBPDerivative::minimum_spacings(order);
    const unsigned int n     = ps.n_real();
    const double       s     = ps.spacing;
    const auto         fail  = [](const std::string &why) {
      throw InputError(
        "Scheme = summation by parts needs the particles of a box lattice "
                 "(Geometry/Shape = box, Geometry/Particle jitter = 0, at least 8 "
                 "(Summation by parts order = 4) or 14 (order 6) Particle "
                 "spacings per side; use Scheme = consistent otherwise): " +
        why);
    };
    if (n == 0 || !(s > 0))
      fail("no particles");
    dealii::Point<dim> lo = ps.position[0], hi = ps.position[0];
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int d = 0; d < dim; ++d)
        {
          lo[d] = std::min(lo[d], ps.position[a][d]);
          hi[d] = std::max(hi[d], ps.position[a][d]);
        }
    std::array<unsigned int, dim> cells;
    std::size_t                   total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        cells[d] = std::lround((hi[d] - lo[d]) / s);
        total *= cells[d] + 1;
        if (cells[d] < least)
          fail("a side has " + std::to_string(cells[d]) + " spacings");
      }
    if (total != n)
      fail("the particles are not a full box lattice");
    unsigned int                  stride = 1;
    std::array<unsigned int, dim> strides;
    for (unsigned int d = 0; d < dim; ++d)
      {
        strides[d] = stride;
        stride *= cells[d] + 1;
      }
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int d = 0; d < dim; ++d)
        {
          const unsigned int i        = (a / strides[d]) % (cells[d] + 1);
          const double       expected = i == cells[d] ? hi[d] : lo[d] + i * s;
          if (std::abs(ps.position[a][d] - expected) > 1e-9 * s)
            fail("particle " + std::to_string(a) +
                 " is off the lattice (jittered?)");
        }
    return cells;
  }

  namespace
  {
    // W^{-1} D^T W D + G along one line (W the norm weights, G the narrow
    // correction): the whole same-axis second difference of one component.
    // In the interior the two 13-point stencils cancel beyond the compact
    // 7-point one (doc/theory.md section 4), so applying the sum costs 7
    // instead of 13 coefficients per output; the entries that cancel (to
    // round-off) are trimmed from the ends of each row.
    BandRows
    axis_second_difference(const SBPDerivative &D)
    {
      const BandRows     &A = D.derivative, &At = D.derivative_transposed;
      const BandRows     &G = D.narrow_correction;
      const unsigned int  N = D.n_points();
      BandRows            B;
      std::vector<double> row(N, 0.0);
      for (unsigned int r = 0; r < N; ++r)
        {
          unsigned int lo = N, hi = 0;
          const auto   add = [&](const unsigned int c, const double v) {
            row[c] += v;
            lo = std::min(lo, c);
            hi = std::max(hi, c + 1);
          };
          for (unsigned int q = 0; q < At.width(r); ++q)
            {
              const unsigned int k = At.first(r) + q;
              const double f = At.values(r)[q] * D.weight(k) / D.weight(r);
              for (unsigned int p = 0; p < A.width(k); ++p)
                add(A.first(k) + p, f * A.values(k)[p]);
            }
          for (unsigned int q = 0; q < G.width(r); ++q)
            add(G.first(r) + q, G.values(r)[q]);
          double largest = 0;
          for (unsigned int c = lo; c < hi; ++c)
            largest = std::max(largest, std::abs(row[c]));
          const double cancelled = 1e-13 * largest;
          while (hi > lo + 1 && std::abs(row[hi - 1]) <= cancelled)
            row[--hi] = 0.0;
          while (lo + 1 < hi && std::abs(row[lo]) <= cancelled)
            row[lo++] = 0.0;
          B.row_first.push_back(lo);
          for (unsigned int c = lo; c < hi; ++c)
            {
              B.entries.push_back(row[c]);
              row[c] = 0.0;
            }
          B.row_start.push_back(B.entries.size());
        }
      return B;
    }
  } // namespace

  template <int dim>
  SummationByPartsOperator<dim>::SummationByPartsOperator(
    const SPHDiscretization<dim> &disc,
    const Material               &material)
    : n(disc.n_particles())
    , derivative(disc.lattice_derivatives())
    , lambda(material.lame_lambda)
    , mu(material.lame_mu)
  {
    if (derivative.size() != dim)
      throw std::logic_error("SummationByPartsOperator needs a discretization "
                             "with Scheme = summation by parts");
    unsigned int st = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        cells[d]  = derivative[d].n_points() - 1;
        stride[d] = st;
        st *= cells[d] + 1;
      }
    assign_on_huge_pages(inverse_norm, n);
    assign_on_huge_pages(norm, n);
    for (unsigned int a = 0; a < n; ++a)
      {
        inverse_norm[a] = 1.0 / disc.volume()[a];
        norm[a]         = 1.0 / inverse_norm[a];
      }
    assign_on_huge_pages(scratch, std::size_t(n) * dim * dim);
    assign_on_huge_pages(component_major, std::size_t(n) * dim);
    // Along axis j component i feels the modulus C_ijij: lambda + 2 mu
    // for i = j (longitudinal), mu otherwise.
    for (unsigned int j = 0; j < dim; ++j)
      {
        const BandRows B = axis_second_difference(derivative[j]);
        for (const double modulus : {lambda + 2 * mu, mu})
          {
            BandRows K = B;
            for (auto &v : K.entries)
              v *= modulus;
            axis_stiffness.push_back(std::move(K));
          }
      }
    const auto split = [](const BandRows &B) {
      XLine L;
      L.interior       = interior_stencil(B);
      const auto block = [&B](const unsigned int r0, const unsigned int r1) {
        typename XLine::EndBlock E;
        if (r1 <= r0)
          return E;
        E.row0   = r0;
        E.n_rows = r1 - r0;
        E.padded = (E.n_rows + 7) / 8 * 8;
        if (E.padded > E.max_rows)
          throw std::logic_error("SummationByPartsOperator: closure block of " +
                                 std::to_string(E.n_rows) + " rows");
        unsigned int c0 = B.first(r0), c1 = 0;
        for (unsigned int r = r0; r < r1; ++r)
          {
            c0 = std::min(c0, B.first(r));
            c1 = std::max(c1, B.first(r) + B.width(r));
          }
        E.col0   = c0;
        E.n_cols = c1 - c0;
        E.columns.assign(std::size_t(E.n_cols) * E.padded, 0.0);
        for (unsigned int r = r0; r < r1; ++r)
          for (unsigned int k = 0; k < B.width(r); ++k)
            E.columns[std::size_t(B.first(r) + k - c0) * E.padded + r - r0] =
              B.values(r)[k];
        return E;
      };
      L.left  = block(0, L.interior.lo);
      L.right = block(L.interior.hi, B.row_first.size());
      return L;
    };
    const auto widen = [this](const BandRows &B) {
      for (unsigned int r = 0; r < B.row_first.size(); ++r)
        max_band_width = std::max(max_band_width, B.width(r));
    };
    for (const auto &K : axis_stiffness)
      widen(K);
    for (const auto &D : derivative)
      {
        widen(D.derivative);
        widen(D.derivative_transposed);
      }
    const auto make_tiles = [this](const BandRows &B) {
      LineTiles          T;
      const unsigned int R = LineTiles::rows_per_tile;
      T.n_rows             = B.row_first.size();
      for (unsigned int r0 = 0; r0 < T.n_rows; r0 += R)
        {
          const unsigned int r1 = std::min(T.n_rows, r0 + R);
          unsigned int       lo = B.first(r0), hi = 0;
          for (unsigned int r = r0; r < r1; ++r)
            {
              lo = std::min(lo, B.first(r));
              hi = std::max(hi, B.first(r) + B.width(r));
            }
          T.first.push_back(lo);
          T.width.push_back(hi - lo);
          T.start.push_back(T.coefficients.size());
          max_band_width = std::max(max_band_width, hi - lo);
          for (unsigned int r = r0; r < r1; ++r)
            {
              std::vector<double> row(hi - lo, 0.0);
              for (unsigned int k = 0; k < B.width(r); ++k)
                row[B.first(r) - lo + k] = B.values(r)[k];
              T.coefficients.insert(T.coefficients.end(),
                                    row.begin(),
                                    row.end());
            }
        }
      return T;
    };
    tiles.resize(4 * dim);
    for (unsigned int j = 1; j < dim; ++j)
      {
        tiles[4 * j]     = make_tiles(derivative[j].derivative);
        tiles[4 * j + 1] = make_tiles(derivative[j].derivative_transposed);
        tiles[4 * j + 2] = make_tiles(axis_stiffness[2 * j]);
        tiles[4 * j + 3] = make_tiles(axis_stiffness[2 * j + 1]);
      }
    x_line = {{split(derivative[0].derivative),
               split(derivative[0].derivative_transposed),
               split(axis_stiffness[0]),
               split(axis_stiffness[1])}};
  }

  template <int dim>
  void
  SummationByPartsOperator<dim>::build_pattern() const
  {
    if (!starts.empty())
      return;
    // Every coupling of the operator: along one axis within the width of a
    // row of D (D_j^T D_j) or the reach of the narrow correction, in one
    // coordinate plane within the reach of D per axis (D_j^T D_k).
    const auto reach_of = [](const BandRows &B) {
      int r_max = 0;
      for (unsigned int r = 0; r < B.row_first.size(); ++r)
        r_max = std::max({r_max,
                          std::abs(int(B.first(r)) - int(r)),
                          std::abs(int(B.first(r) + B.width(r)) - 1 - int(r))});
      return r_max;
    };
    int reach = 0, along = 0;
    for (const auto &D : derivative)
      {
        reach = std::max(reach, reach_of(D.derivative));
        along = std::max(along, reach_of(D.narrow_correction));
        for (unsigned int r = 0; r < D.derivative.row_first.size(); ++r)
          along = std::max(along, int(D.derivative.width(r)) - 1);
      }
    starts.assign(1, 0);
    for (unsigned int a = 0; a < n; ++a)
      {
        std::array<int, 3> i{{0, 0, 0}}, lo{{0, 0, 0}}, hi{{0, 0, 0}};
        for (unsigned int d = 0; d < dim; ++d)
          {
            i[d]  = (a / stride[d]) % (cells[d] + 1);
            lo[d] = std::max(0, i[d] - along);
            hi[d] = std::min(int(cells[d]), i[d] + along);
          }
        for (int z = lo[2]; z <= hi[2]; ++z)
          for (int y = lo[1]; y <= hi[1]; ++y)
            for (int x = lo[0]; x <= hi[0]; ++x)
              {
                const int    c[3] = {x, y, z};
                unsigned int b = 0, moved = 0;
                int          widest = 0;
                for (unsigned int d = 0; d < dim; ++d)
                  {
                    b += c[d] * stride[d];
                    const int o = std::abs(c[d] - i[d]);
                    moved += o > 0;
                    widest = std::max(widest, o);
                  }
                if (moved <= 1 || (moved == 2 && widest <= reach))
                  cols.push_back(b);
              }
        starts.push_back(cols.size());
      }
  }

  namespace
  {
    // Eight doubles, one AVX-512 register with -march=native (two or four
    // narrower ones without it).
    constexpr unsigned int V = 8;
    typedef double Pack __attribute__((vector_size(V * sizeof(double))));

    inline Pack
    load(const double *const p)
    {
      Pack v;
      std::memcpy(&v, p, sizeof(v));
      return v;
    }

    inline void
    store(double *const p, const Pack &v)
    {
      std::memcpy(p, &v, sizeof(v));
    }

    inline Pack
    splat(const double c)
    {
      return Pack{c, c, c, c, c, c, c, c};
    }

    // The particle-major vectors (x0 y0 z0 x1 ...) of the solver and the
    // component-major lines of the passes, eight particles at a time: two
    // two-register permutations per register instead of 24 scalar moves.
    typedef long long Lanes __attribute__((vector_size(V * sizeof(double))));

    inline void
    deinterleave_3(const double *const in, Pack &x, Pack &y, Pack &z)
    {
      const Pack a = load(in), b = load(in + V), c = load(in + 2 * V);
      x = __builtin_shuffle(__builtin_shuffle(a, b, Lanes{0, 3, 6, 9, 12, 15}),
                            c,
                            Lanes{0, 1, 2, 3, 4, 5, 10, 13});
      y = __builtin_shuffle(__builtin_shuffle(a, b, Lanes{1, 4, 7, 10, 13}),
                            c,
                            Lanes{0, 1, 2, 3, 4, 8, 11, 14});
      z = __builtin_shuffle(__builtin_shuffle(a, b, Lanes{2, 5, 8, 11, 14}),
                            c,
                            Lanes{0, 1, 2, 3, 4, 9, 12, 15});
    }

    inline void
    interleave_3(const Pack &x, const Pack &y, const Pack &z, double *const out)
    {
      store(out,
            __builtin_shuffle(
              __builtin_shuffle(x, y, Lanes{0, 8, 0, 1, 9, 0, 2, 10}),
              z,
              Lanes{0, 1, 8, 3, 4, 9, 6, 7}));
      store(out + V,
            __builtin_shuffle(
              __builtin_shuffle(x, y, Lanes{0, 3, 11, 0, 4, 12, 0, 5}),
              z,
              Lanes{10, 1, 2, 11, 4, 5, 12, 7}));
      store(out + 2 * V,
            __builtin_shuffle(
              __builtin_shuffle(x, y, Lanes{13, 0, 6, 14, 0, 7, 15, 0}),
              z,
              Lanes{0, 13, 2, 3, 14, 5, 6, 15}));
    }

    // Why chunks: the sum of one group of eight outputs over its sources is
    // a chain of dependent FMAs (4 cycles each on Zen 5), so one group at a
    // time runs at a quarter of an FMA per cycle. G groups summed side by
    // side are G independent chains, and each output is still summed in the
    // same order.
    constexpr unsigned int max_chunk = 6;
    // Output lines per tile along y and z (LineTiles::rows_per_tile).
    constexpr unsigned int tile_rows = 4;

    // Balanced chunk sizes (at most `most`) for n groups: calls
    // chunk(first, G) with G in [1, most].
    template <typename Chunk>
    void
    for_chunks(const unsigned int n,
               const Chunk       &chunk,
               const unsigned int most = max_chunk)
    {
      for (unsigned int g0 = 0; g0 < n;)
        {
          const unsigned int left   = n - g0;
          const unsigned int chunks = (left + most - 1) / most;
          const unsigned int G      = (left + chunks - 1) / chunks;
          chunk(g0, G);
          g0 += G;
        }
    }

    // f(std::integral_constant<unsigned int, v>()) for v in [1, N]: the
    // kernels below take their run-time sizes as template arguments.
    template <unsigned int N, typename F>
    void
    with_constant(const unsigned int v, const F &f)
    {
      if constexpr (N > 0)
        {
          if (v == N)
            f(std::integral_constant<unsigned int, N>());
          else
            with_constant<N - 1>(v, f);
        }
    }

    // One group of up to eight rows of a closure block times one input
    // line: out[t] = sum_c column[c * padded + t] in[c], t < rows.
    struct BlockRows
    {
      const double *column;
      const double *in;
      double       *out;
      unsigned int  rows;
    };

    // G groups of block rows side by side (independent chains, each row
    // summed over the columns in increasing order).
    template <unsigned int G>
    void
    block_chunk(const BlockRows *const b,
                const unsigned int     n_cols,
                const unsigned int     padded)
    {
      Pack acc[G];
#pragma GCC unroll 8
      for (unsigned int g = 0; g < G; ++g)
        acc[g] = Pack{};
      for (unsigned int c = 0; c < n_cols; ++c)
#pragma GCC unroll 8
        for (unsigned int g = 0; g < G; ++g)
          acc[g] += load(b[g].column + c * padded) * splat(b[g].in[c]);
#pragma GCC unroll 8
      for (unsigned int g = 0; g < G; ++g)
        if (b[g].rows == V)
          store(b[g].out, acc[g]);
        else
          for (unsigned int t = 0; t < b[g].rows; ++t)
            b[g].out[t] = acc[g][t];
    }

    // R output lines (a tile of a band along y or z) from the L source
    // lines of the tile, G groups of eight outputs per line: each source
    // group loaded once feeds all R rows. Each output is summed over its
    // source lines in increasing order (zero coefficients outside its band:
    // adding 0 * s changes nothing), as a row-by-row product would.
    template <bool accumulate, unsigned int R, unsigned int G>
    void
    tile_chunk(const double *const        C,
               const unsigned int         L,
               const double *const *const src,
               const unsigned int *const  x,
               double *const *const       out)
    {
      Pack acc[R][G];
#pragma GCC unroll 4
      for (unsigned int r = 0; r < R; ++r)
#pragma GCC unroll 8
        for (unsigned int g = 0; g < G; ++g)
          acc[r][g] = accumulate ? load(out[r] + x[g]) : Pack{};
      for (unsigned int l = 0; l < L; ++l)
        {
          Pack s[G];
#pragma GCC unroll 8
          for (unsigned int g = 0; g < G; ++g)
            s[g] = load(src[l] + x[g]);
#pragma GCC unroll 4
          for (unsigned int r = 0; r < R; ++r)
            {
              const Pack c = splat(C[r * L + l]);
#pragma GCC unroll 8
              for (unsigned int g = 0; g < G; ++g)
                acc[r][g] += c * s[g];
            }
        }
#pragma GCC unroll 4
      for (unsigned int r = 0; r < R; ++r)
#pragma GCC unroll 8
        for (unsigned int g = 0; g < G; ++g)
          store(out[r] + x[g], acc[r][g]);
    }

    // out[r][x] = (accumulate ? out[r][x] : 0) + sum_l C[r L + l] src[l][x]
    // for the R = rows rows of one tile, x < nx. Chunks of at most four
    // groups for three or four rows keep the R x G sums, the G source groups
    // and a coefficient in the 32 vector registers.
    template <bool accumulate>
    void
    combine_tile(const double *const        C,
                 const unsigned int         R,
                 const unsigned int         L,
                 const double *const *const src,
                 const unsigned int         nx,
                 double *const *const       out)
    {
      if (nx < V) // a short interior along x on a small box
        {
          for (unsigned int r = 0; r < R; ++r)
            for (unsigned int x = 0; x < nx; ++x)
              {
                double sum = accumulate ? out[r][x] : 0.0;
                for (unsigned int l = 0; l < L; ++l)
                  sum += C[r * L + l] * src[l][x];
                out[r][x] = sum;
              }
          return;
        }
      const unsigned int full = nx / V, groups = full + (nx % V != 0);
      for_chunks(
        groups,
        [&](const unsigned int g0, const unsigned int G) {
          unsigned int x[max_chunk];
          for (unsigned int g = 0; g < G; ++g)
            x[g] = g0 + g < full ? (g0 + g) * V : nx - V;
          with_constant<tile_rows>(R, [&](auto r) {
            with_constant<max_chunk>(G, [&](auto g) {
              tile_chunk<accumulate, decltype(r)::value, decltype(g)::value>(
                C,
                L,
                src,
                x,
                out);
            });
          });
        },
        R >= 3 ? 4 : max_chunk);
    }

    // out_m = B in_m along one line for m inputs at once (contiguous in and
    // out): the closure rows at both ends as dense blocks, all their row
    // groups of all inputs side by side; the interior as one translated
    // stencil per input. src: scratch for the stencil's source pointers
    // (at least its width).
    template <typename Line>
    void
    apply_along_x(const Line                &L,
                  const double *const *const in,
                  double *const *const       out,
                  const unsigned int         m,
                  const double             **src)
    {
      // The two ends share a chunk when their blocks have the same shape
      // (always, unless the line's two faces have different closures).
      constexpr unsigned int max_groups =
        2 * 3 * (Line::EndBlock::max_rows / V);
      BlockRows    rows[max_groups];
      unsigned int n_rows_total = 0;
      const auto   add_block    = [&](const auto &E) {
        for (unsigned int i = 0; i < m; ++i)
          for (unsigned int r0 = 0; r0 < E.n_rows; r0 += V)
            rows[n_rows_total++] = {E.columns.data() + r0,
                                    in[i] + E.col0,
                                    out[i] + E.row0 + r0,
                                    std::min(V, E.n_rows - r0)};
      };
      const auto run = [&](const unsigned int first,
                           const unsigned int last,
                           const auto        &E) {
        for_chunks(last - first, [&](const unsigned int g0, const unsigned G) {
          const BlockRows *b = rows + first + g0;
          with_constant<max_chunk>(G, [&](auto g) {
            block_chunk<decltype(g)::value>(b, E.n_cols, E.padded);
          });
        });
      };
      add_block(L.left);
      if (L.right.n_cols == L.left.n_cols && L.right.padded == L.left.padded)
        {
          add_block(L.right);
          run(0, n_rows_total, L.left);
        }
      else
        {
          run(0, n_rows_total, L.left);
          const unsigned int first = n_rows_total;
          add_block(L.right);
          run(first, n_rows_total, L.right);
        }
      const auto &S = L.interior;
      for (unsigned int i = 0; i < m; ++i)
        {
          for (unsigned int k = 0; k < S.width; ++k)
            src[k] = in[i] + S.offset + S.lo + k;
          double *const line = out[i] + S.lo;
          combine_tile<false>(S.values, 1, S.width, src, S.hi - S.lo, &line);
        }
    }

    // A tile of lattice lines along x: rows[j] lines from origin[j] along y
    // (j = 1) and z (j = 2); stride[j] is the particle stride along axis j
    // (0 for an axis the lattice does not have), base(ly, lz) the first
    // particle of the tile's line (ly, lz).
    struct Tile
    {
      std::array<unsigned int, 3> origin, rows;
      std::array<std::size_t, 3>  stride;
      std::size_t
      base(const unsigned int ly, const unsigned int lz) const
      {
        return (origin[1] + ly) * stride[1] + (origin[2] + lz) * stride[2];
      }
      // For the bands along axis j (1 or 2): the tile's rows of lines across
      // it (along the other of y, z), and the particle offset of row l2.
      unsigned int
      across(const unsigned int j) const
      {
        return rows[3 - j];
      }
      std::size_t
      across_offset(const unsigned int j, const unsigned int l2) const
      {
        return (origin[3 - j] + l2) * stride[3 - j];
      }
    };
  } // namespace

  // The passes run over tiles of up to 4 (x 4) lattice lines along x
  // (contiguous particles), on component-major copies of the fields (U[i n
  // + a], P[(i dim + j) n + a]) so that every inner loop is contiguous.
  // Along x the interior is one translated stencil and the end rows are a
  // dense block, applied eight outputs per register; along y and z the
  // tile's lines of one row of lines are summed from their band's source
  // lines together (LineTiles).
  template <int dim>
  template <typename Body>
  void
  SummationByPartsOperator<dim>::for_tiles(const Body &body) const
  {
    // Tile t_j along axis j > 0: rows [4 t_j, 4 t_j + rows); in 2D one
    // "row" along z.
    const unsigned int T1 = tiles[4].n_tiles();
    const unsigned int T2 = dim == 3 ? tiles[8].n_tiles() : 1;
#pragma omp for schedule(static)
    for (unsigned int t = 0; t < T1 * T2; ++t)
      {
        const unsigned int t1 = t % T1, t2 = t / T1;
        const Tile         tile{
          {{0,
                    t1 * LineTiles::rows_per_tile,
            dim == 3 ? t2 * LineTiles::rows_per_tile : 0}},
          {{1, tiles[4].rows(t1), dim == 3 ? tiles[8].rows(t2) : 1}},
          {{stride[0], stride[1], dim == 3 ? stride[dim - 1] : 0}}};
        body(tile);
      }
  }

  template <int dim>
  void
  SummationByPartsOperator<dim>::vmult(std::vector<double>       &dst,
                                       const std::vector<double> &src) const
  {
    const unsigned int     nx  = cells[0] + 1;
    const double           lam = lambda, m = mu;
    double *const          P = scratch.data();
    double *const          U = component_major.data();
    constexpr unsigned int R = LineTiles::rows_per_tile;
    static_assert(R == tile_rows, "combine_tile handles up to tile_rows rows");
    constexpr unsigned int dd   = dim * dim;
    constexpr unsigned int most = dim == 3 ? R * R : R;

    // One parallel region for both passes (the second's tiles wait for the
    // first's at the end of its loop).
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (unsigned int a0 = 0; a0 < n; a0 += V)
        if (dim == 3 && a0 + V <= n)
          {
            Pack x, y, z;
            deinterleave_3(src.data() + std::size_t(a0) * dim, x, y, z);
            store(U + a0, x);
            store(U + n + a0, y);
            store(U + 2 * std::size_t(n) + a0, z);
          }
        else
          for (unsigned int a = a0; a < std::min(n, a0 + V); ++a)
            for (unsigned int i = 0; i < dim; ++i)
              U[std::size_t(i) * n + a] = src[std::size_t(a) * dim + i];

      // Pass 1: P_ij = H sigma_ij(grad u) on every line of a tile; g holds
      // the tile's gradients, g[((lz dd + i dim + j) ry + ly) nx + x]: the
      // tile's lines of one plane z are contiguous, as they are in U and P,
      // so that the band along z runs over them as one stream.
      std::vector<double>         g(most * dd * nx);
      std::vector<const double *> lines(max_band_width);
      for_tiles([&](const Tile &tile) {
        const auto        &o = tile.origin, &rows = tile.rows;
        const unsigned int ry = rows[1], rz = rows[2];
        const auto         grad = [&](const unsigned int ly,
                              const unsigned int lz,
                              const unsigned int ij) {
          return g.data() + ((lz * dd + ij) * ry + ly) * nx;
        };
        for (unsigned int lz = 0; lz < rz; ++lz)
          for (unsigned int ly = 0; ly < ry; ++ly)
            {
              const double *in[dim];
              double       *out[dim];
              for (unsigned int i = 0; i < dim; ++i)
                {
                  in[i]  = U + std::size_t(i) * n + tile.base(ly, lz);
                  out[i] = grad(ly, lz, i * dim);
                }
              apply_along_x(x_line[0], in, out, dim, lines.data());
            }
        // Along y (each row of lines at fixed z), then along z (fixed y).
        for (unsigned int j = 1; j < dim; ++j)
          {
            const LineTiles   &T = tiles[4 * j];
            const unsigned int t = o[j] / R, L = T.width[t];
            const double      *C      = T.coefficients.data() + T.start[t];
            const unsigned int n_rows = rows[j];
            // Along z all ry lines of a plane at once (one stream of ry nx).
            const unsigned int n_across = j == 2 ? 1 : tile.across(j);
            const unsigned int length   = j == 2 ? ry * nx : nx;
            for (unsigned int l2 = 0; l2 < n_across; ++l2)
              for (unsigned int i = 0; i < dim; ++i)
                {
                  double *out[R];
                  for (unsigned int r = 0; r < n_rows; ++r)
                    out[r] = j == 1 ? grad(r, l2, i * dim + j)
                                    : grad(0, r, i * dim + j);
                  // The source lines: rows first + l along axis j.
                  const std::size_t fixed =
                    std::size_t(i) * n + tile.across_offset(j, l2);
                  for (unsigned int l = 0; l < L; ++l)
                    lines[l] = U + fixed + (T.first[t] + l) * tile.stride[j];
                  combine_tile<false>(C, n_rows, L, lines.data(), length, out);
                }
          }
        // H times Hooke's law without the terms that the same-axis second
        // differences of the second pass apply (C_ijij D_j^T H D_j u_i; the
        // compact stencils of axis_stiffness): P_ij = H mu D_i u_j for
        // i != j, P_ii = H lambda sum_{k != i} D_k u_k. Row i of the second
        // pass sums D_j^T P_ij, so P need not be symmetric.
        for (unsigned int lz = 0; lz < rz; ++lz)
          for (unsigned int ly = 0; ly < ry; ++ly)
            {
              const std::size_t   b = tile.base(ly, lz);
              const double *const H = norm.data() + b;
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  {
                    double *const out = P + std::size_t(i * dim + j) * n + b;
                    if (i != j)
                      {
                        const double *const gji = grad(ly, lz, j * dim + i);
#pragma omp simd
                        for (unsigned int x = 0; x < nx; ++x)
                          out[x] = H[x] * (m * gji[x]);
                      }
                    else
                      {
                        // The other two (one) diagonal gradients.
                        const double *const g1 =
                          grad(ly, lz, ((i + 1) % dim) * (dim + 1));
                        const double *const g2 =
                          grad(ly, lz, ((i + dim - 1) % dim) * (dim + 1));
                        if (dim == 3)
                          {
#pragma omp simd
                            for (unsigned int x = 0; x < nx; ++x)
                              out[x] = H[x] * (lam * (g1[x] + g2[x]));
                          }
                        else
                          {
#pragma omp simd
                            for (unsigned int x = 0; x < nx; ++x)
                              out[x] = H[x] * (lam * g1[x]);
                          }
                      }
                  }
            }
      });

      // Pass 2: (L u)_b = -H_b^{-1} sum_j (D_j^T P_.j)_b - sum_j (K_j u)_b.
      apply_transposed(dst, P, U);
    }
  }

  template <int dim>
  void
  SummationByPartsOperator<dim>::apply_transposed(std::vector<double> &dst,
                                                  const double        *P,
                                                  const double        *U) const
  {
    const unsigned int     nx   = cells[0] + 1;
    constexpr unsigned int R    = LineTiles::rows_per_tile;
    constexpr unsigned int most = dim == 3 ? R * R : R;
    {
      // f: sum_j D_j^T P_.j; c: sum_j K_j u (already divided by the norm),
      // f[((lz dim + i) ry + ly) nx + x] (pass 1's layout).
      std::vector<double>         f(most * dim * nx), c(most * dim * nx);
      std::vector<const double *> lines(max_band_width);
      for_tiles([&](const Tile &tile) {
        const auto        &o = tile.origin, &rows = tile.rows;
        const unsigned int ry = rows[1], rz = rows[2];
        const auto         at = [&](std::vector<double> &v,
                            const unsigned int   ly,
                            const unsigned int   lz,
                            const unsigned int   i) {
          return v.data() + ((lz * dim + i) * ry + ly) * nx;
        };
        for (unsigned int lz = 0; lz < rz; ++lz)
          for (unsigned int ly = 0; ly < ry; ++ly)
            {
              // D_0^T on P_.0; K_0 on u_0 (longitudinal) and on the others.
              const double *in_p[dim], *in_u[dim];
              double       *out_f[dim], *out_c[dim];
              for (unsigned int i = 0; i < dim; ++i)
                {
                  in_p[i] =
                    P + std::size_t(i * dim + 0) * n + tile.base(ly, lz);
                  out_f[i] = at(f, ly, lz, i);
                  in_u[i]  = U + std::size_t(i) * n + tile.base(ly, lz);
                  out_c[i] = at(c, ly, lz, i);
                }
              apply_along_x(x_line[1], in_p, out_f, dim, lines.data());
              apply_along_x(x_line[2], in_u, out_c, 1, lines.data());
              apply_along_x(x_line[3],
                            in_u + 1,
                            out_c + 1,
                            dim - 1,
                            lines.data());
            }
        for (unsigned int j = 1; j < dim; ++j)
          {
            const unsigned int t = o[j] / R, n_rows = rows[j];
            const unsigned int n_across = j == 2 ? 1 : tile.across(j);
            const unsigned int length   = j == 2 ? ry * nx : nx;
            for (unsigned int l2 = 0; l2 < n_across; ++l2)
              {
                const std::size_t fixed = tile.across_offset(j, l2);
                // D_j^T on P_.j into f, K_j on u into c.
                for (unsigned int i = 0; i < dim; ++i)
                  for (const bool stiffness : {false, true})
                    {
                      const LineTiles &T =
                        tiles[4 * j + (stiffness ? (i == j ? 2 : 3) : 1)];
                      const unsigned int L = T.width[t];
                      const double      *base_field =
                        stiffness ? U + std::size_t(i) * n
                                       : P + std::size_t(i * dim + j) * n;
                      double *out[R];
                      for (unsigned int r = 0; r < n_rows; ++r)
                        out[r] = j == 1 ? at(stiffness ? c : f, r, l2, i)
                                        : at(stiffness ? c : f, 0, r, i);
                      for (unsigned int l = 0; l < L; ++l)
                        lines[l] = base_field + fixed +
                                   (T.first[t] + l) * tile.stride[j];
                      combine_tile<true>(T.coefficients.data() + T.start[t],
                                         n_rows,
                                         L,
                                         lines.data(),
                                         length,
                                         out);
                    }
              }
          }
        for (unsigned int lz = 0; lz < rz; ++lz)
          for (unsigned int ly = 0; ly < ry; ++ly)
            {
              const std::size_t b = tile.base(ly, lz);
              const double     *fl[dim], *cl[dim];
              for (unsigned int i = 0; i < dim; ++i)
                {
                  fl[i] = at(f, ly, lz, i);
                  cl[i] = at(c, ly, lz, i);
                }
              const double *const inv = inverse_norm.data() + b;
              double *const       d   = dst.data() + b * dim;
              unsigned int        x0  = 0;
              if constexpr (dim == 3)
                for (; x0 + V <= nx; x0 += V)
                  {
                    const Pack h = load(inv + x0);
                    Pack       v[dim];
                    for (unsigned int i = 0; i < dim; ++i)
                      v[i] = -h * load(fl[i] + x0) - load(cl[i] + x0);
                    interleave_3(v[0], v[1], v[2], d + x0 * dim);
                  }
              for (unsigned int x = x0; x < nx; ++x)
                for (unsigned int i = 0; i < dim; ++i)
                  d[x * dim + i] = -inv[x] * fl[i][x] - cl[i][x];
            }
      });
    }
  }

  template <int dim>
  std::size_t
  SummationByPartsOperator<dim>::memory_consumption() const
  {
    return (inverse_norm.size() + norm.size() + scratch.size() +
            component_major.size()) *
             sizeof(double) +
           (starts.size() + cols.size()) * sizeof(unsigned int);
  }

  template class SummationByPartsOperator<2>;
  template class SummationByPartsOperator<3>;
} // namespace elastosph
