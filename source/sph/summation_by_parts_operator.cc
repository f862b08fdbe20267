#include <elastosph/base/exceptions.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/summation_by_parts_operator.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
    inverse_norm.resize(n);
    for (unsigned int a = 0; a < n; ++a)
      inverse_norm[a] = 1.0 / disc.volume()[a];
    scratch.assign(std::size_t(n) * dim * dim, 0.0);
    component_major.assign(std::size_t(n) * dim, 0.0);
    // Along axis j component i feels the modulus C_ijij: lambda + 2 mu
    // for i = j (longitudinal), mu otherwise.
    for (unsigned int j = 0; j < dim; ++j)
      for (const double modulus : {lambda + 2 * mu, mu})
        {
          BandRows K = derivative[j].narrow_correction;
          for (auto &v : K.entries)
            v *= modulus;
          axis_stiffness.push_back(std::move(K));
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
    // out = B in along one line (contiguous in and out). Each output is
    // summed over its columns in increasing order, as a row-by-row dot
    // product would: the end blocks column by column across their rows,
    // the interior one translated stencil per output (vectorised over x).
    template <typename Line>
    void
    apply_along_x(const Line &L, const double *const in, double *const out)
    {
      // Eight outputs at a time in one register: acc[j] += c * in[...+ j].
      constexpr unsigned int V = 8;
      for (const auto *E : {&L.left, &L.right})
        for (unsigned int r0 = 0; r0 < E->n_rows; r0 += V)
          {
            double        acc[V] = {};
            const double *a      = E->columns.data() + r0;
            for (unsigned int c = 0; c < E->n_cols; ++c, a += E->padded)
              {
                const double v = in[E->col0 + c];
#pragma omp simd
                for (unsigned int j = 0; j < V; ++j)
                  acc[j] += a[j] * v;
              }
            for (unsigned int j = 0; j < V && r0 + j < E->n_rows; ++j)
              out[E->row0 + r0 + j] = acc[j];
          }
      const auto         &S = L.interior;
      const double *const q = in + S.offset;
      unsigned int        x = S.lo;
      for (; x + V <= S.hi; x += V)
        {
          double acc[V] = {};
          for (unsigned int k = 0; k < S.width; ++k)
            {
              const double  c  = S.values[k];
              const double *qk = q + x + k;
#pragma omp simd
              for (unsigned int j = 0; j < V; ++j)
                acc[j] += c * qk[j];
            }
#pragma omp simd
          for (unsigned int j = 0; j < V; ++j)
            out[x + j] = acc[j];
        }
      for (; x < S.hi; ++x)
        {
          double sum = 0;
          for (unsigned int k = 0; k < S.width; ++k)
            sum += S.values[k] * q[x + k];
          out[x] = sum;
        }
    }

    // out[x] = (accumulate ? out[x] : 0) + sum_k c[k] src[k][x], x < nx:
    // one row of a band matrix across lines (w source lines), summed in
    // the order of k with the partial sums in one register per 8 outputs.
    // The last, partial group is an overlapping full group computed first
    // (from the untouched out) and written last.
    template <bool accumulate>
    void
    combine_lines(const double *const        c,
                  const double *const *const src,
                  const unsigned int         w,
                  const unsigned int         nx,
                  double *const              out)
    {
      constexpr unsigned int V = 8;
      const auto group = [&](const unsigned int x, double *const result) {
        double acc[V];
#pragma omp simd
        for (unsigned int j = 0; j < V; ++j)
          acc[j] = accumulate ? out[x + j] : 0.0;
        for (unsigned int k = 0; k < w; ++k)
          {
            const double        ck = c[k];
            const double *const sk = src[k] + x;
#pragma omp simd
            for (unsigned int j = 0; j < V; ++j)
              acc[j] += ck * sk[j];
          }
#pragma omp simd
        for (unsigned int j = 0; j < V; ++j)
          result[j] = acc[j];
      };
      if (nx < V) // not on a lattice this operator accepts; kept correct
        {
          for (unsigned int x = 0; x < nx; ++x)
            {
              double sum = accumulate ? out[x] : 0.0;
              for (unsigned int k = 0; k < w; ++k)
                sum += c[k] * src[k][x];
              out[x] = sum;
            }
          return;
        }
      const unsigned int full = nx / V * V;
      double             tail[V];
      if (full < nx)
        group(nx - V, tail);
      for (unsigned int x = 0; x < full; x += V)
        group(x, out + x);
      for (unsigned int x = full; x < nx; ++x)
        out[x] = tail[x - (nx - V)];
    }
  } // namespace

  // The passes run over lattice lines along x (contiguous particles), on
  // component-major copies of the fields (U[i n + a], P[(i dim + j) n + a])
  // so that every inner loop is contiguous. Along an axis j > 0 the stencil
  // depends only on the line's own index i_j: each output line sums its
  // band's source lines in registers; along x the interior is one
  // translated stencil and the end rows are a dense block, both applied
  // eight outputs per register.
  template <int dim>
  void
  SummationByPartsOperator<dim>::vmult(std::vector<double>       &dst,
                                       const std::vector<double> &src) const
  {
    const unsigned int nx      = cells[0] + 1;
    const unsigned int n_lines = n / nx;
    const double       lam = lambda, m = mu;
    double *const      P = scratch.data();
    double *const      U = component_major.data();

#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int i = 0; i < dim; ++i)
          U[std::size_t(i) * n + a] = src[std::size_t(a) * dim + i];

      // Pass 1: P_ij = H sigma_ij(grad u) on every line.
      std::vector<double>         g(dim * dim * nx); // g[(i*dim+j)*nx+x]
      std::vector<const double *> src(max_band_width);
#pragma omp for schedule(static)
      for (unsigned int line = 0; line < n_lines; ++line)
        {
          const unsigned int base = line * nx;
          for (unsigned int i = 0; i < dim; ++i)
            apply_along_x(x_line[0],
                          U + std::size_t(i) * n + base,
                          g.data() + (i * dim + 0) * nx);
          for (unsigned int j = 1; j < dim; ++j)
            {
              const BandRows    &D  = derivative[j].derivative;
              const unsigned int ij = (base / stride[j]) % (cells[j] + 1);
              const unsigned int f = D.first(ij), w = D.width(ij);
              const double      *v = D.values(ij);
              for (unsigned int i = 0; i < dim; ++i)
                {
                  for (unsigned int k = 0; k < w; ++k)
                    src[k] = U + std::size_t(i) * n + base +
                             (f + k) * stride[j] - ij * stride[j];
                  combine_lines<false>(v,
                                       src.data(),
                                       w,
                                       nx,
                                       g.data() + (i * dim + j) * nx);
                }
            }
            // Hooke's law times the norm.
#pragma omp simd
          for (unsigned int x = 0; x < nx; ++x)
            {
              const unsigned int a  = base + x;
              const double       H  = 1.0 / inverse_norm[a];
              double             tr = 0;
              for (unsigned int i = 0; i < dim; ++i)
                tr += g[(i * dim + i) * nx + x];
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  P[std::size_t(i * dim + j) * n + a] =
                    H * (m * (g[(i * dim + j) * nx + x] +
                              g[(j * dim + i) * nx + x]) +
                         (i == j ? lam * tr : 0.0));
            }
        }
    }

    // Pass 2: (L u)_b = -H_b^{-1} sum_j (D_j^T P_.j)_b - sum_j (K_j u)_b.
    apply_transposed(dst, P, U);
  }

  template <int dim>
  void
  SummationByPartsOperator<dim>::apply_transposed(std::vector<double> &dst,
                                                  const double        *P,
                                                  const double        *U) const
  {
    const unsigned int nx      = cells[0] + 1;
    const unsigned int n_lines = n / nx;
#pragma omp parallel
    {
      // f: sum_j D_j^T P_.j; c: sum_j K_j u (already divided by the norm).
      std::vector<double>         f(dim * nx), c(dim * nx); // f[i * nx + x]
      std::vector<const double *> src(max_band_width);
#pragma omp for schedule(static)
      for (unsigned int line = 0; line < n_lines; ++line)
        {
          const unsigned int base = line * nx;
          for (unsigned int i = 0; i < dim; ++i)
            {
              apply_along_x(x_line[1],
                            P + std::size_t(i * dim + 0) * n + base,
                            f.data() + i * nx);
              const unsigned int k0 = i == 0 ? 0 : 1;
              apply_along_x(x_line[2 + k0],
                            U + std::size_t(i) * n + base,
                            c.data() + i * nx);
            }
          for (unsigned int j = 1; j < dim; ++j)
            {
              const unsigned int ij = (base / stride[j]) % (cells[j] + 1);
              const BandRows    &B  = derivative[j].derivative_transposed;
              const unsigned int r = B.first(ij), w = B.width(ij);
              const double      *v = B.values(ij);
              for (unsigned int i = 0; i < dim; ++i)
                {
                  for (unsigned int k = 0; k < w; ++k)
                    src[k] = P + std::size_t(i * dim + j) * n + base +
                             (r + k) * stride[j] - ij * stride[j];
                  combine_lines<true>(v, src.data(), w, nx, f.data() + i * nx);
                }
              for (unsigned int i = 0; i < dim; ++i)
                {
                  const BandRows &K = axis_stiffness[2 * j + (i == j ? 0 : 1)];
                  const unsigned int rk = K.first(ij), wk = K.width(ij);
                  for (unsigned int k = 0; k < wk; ++k)
                    src[k] = U + std::size_t(i) * n + base +
                             (rk + k) * stride[j] - ij * stride[j];
                  combine_lines<true>(K.values(ij),
                                      src.data(),
                                      wk,
                                      nx,
                                      c.data() + i * nx);
                }
            }
          double *d = dst.data() + std::size_t(base) * dim;
          for (unsigned int x = 0; x < nx; ++x)
            for (unsigned int i = 0; i < dim; ++i)
              d[x * dim + i] =
                -inverse_norm[base + x] * f[i * nx + x] - c[i * nx + x];
        }
    }
  }

  template <int dim>
  std::size_t
  SummationByPartsOperator<dim>::memory_consumption() const
  {
    return (inverse_norm.size() + scratch.size() + component_major.size()) *
             sizeof(double) +
           (starts.size() + cols.size()) * sizeof(unsigned int);
  }

  template class SummationByPartsOperator<2>;
  template class SummationByPartsOperator<3>;
} // namespace elastosph
