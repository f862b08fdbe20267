#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/very_weak_operator.h>

#include <Eigen/Dense>

#include <algorithm>

namespace elastosph
{
  namespace
  {
    // Quadratic monomials q_m(r) of r = (x - x_a) / s: 1, r_i, r_i r_j.
    template <int dim>
    constexpr unsigned int n_monomials = dim == 2 ? 6 : 10;

    // Exponents of each monomial per axis.
    template <int dim>
    std::array<std::array<unsigned int, dim>, n_monomials<dim>>
    exponents()
    {
      std::array<std::array<unsigned int, dim>, n_monomials<dim>> e{};
      unsigned int                                                m = 1;
      for (unsigned int i = 0; i < dim; ++i)
        e[m++][i] = 1;
      for (unsigned int i = 0; i < dim; ++i)
        e[m++][i] = 2;
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = i + 1; j < dim; ++j)
          {
            e[m][i] = 1;
            e[m][j] = 1;
            ++m;
          }
      return e;
    }

    double
    power(const double x, const unsigned int p)
    {
      return p == 0 ? 1.0 : p == 1 ? x : x * x;
    }

    // Value, gradient (d/dr) and Hessian (constant) of a monomial.
    template <int dim>
    double
    monomial(const std::array<unsigned int, dim> &e,
             const dealii::Tensor<1, dim>        &r)
    {
      double v = 1;
      for (unsigned int i = 0; i < dim; ++i)
        v *= power(r[i], e[i]);
      return v;
    }

    template <int dim>
    dealii::Tensor<1, dim>
    monomial_gradient(const std::array<unsigned int, dim> &e,
                      const dealii::Tensor<1, dim>        &r)
    {
      dealii::Tensor<1, dim> g;
      for (unsigned int i = 0; i < dim; ++i)
        if (e[i] > 0)
          {
            double v = e[i] * power(r[i], e[i] - 1);
            for (unsigned int j = 0; j < dim; ++j)
              if (j != i)
                v *= power(r[j], e[j]);
            g[i] = v;
          }
      return g;
    }

    template <int dim>
    dealii::Tensor<2, dim>
    monomial_hessian(const std::array<unsigned int, dim> &e)
    {
      dealii::Tensor<2, dim> H;
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          if (i == j && e[i] == 2)
            H[i][i] = 2;
          else if (i != j && e[i] == 1 && e[j] == 1)
            {
              bool only = true;
              for (unsigned int k = 0; k < dim; ++k)
                if (k != i && k != j && e[k] != 0)
                  only = false;
              H[i][j] = only ? 1.0 : 0.0;
            }
      return H;
    }
  } // namespace

  template <int dim>
  VeryWeakOperator<dim>::VeryWeakOperator(const SPHDiscretization<dim> &disc,
                                          const Material &material)
  {
    const unsigned int n      = disc.n_particles();
    const auto        &x      = disc.particles().position;
    const auto        &nb     = disc.neighbors();
    const auto        &kernel = disc.kernel();
    const auto        &V      = disc.volume();
    const auto        &alpha  = disc.alpha();
    const double       lambda = material.lame_lambda;
    const double       mu     = material.lame_mu;
    const bool   consistent   = disc.parameters().scheme == Scheme::consistent;
    const double s            = disc.particles().spacing;
    const double R            = kernel.support_radius();

    // Rows whose support meets the boundary: in the consistent scheme their
    // correction needs a stencil of at least three spacings, because the
    // support of a boundary particle at h = s holds only two layers.
    std::vector<bool> near_boundary(n, false);
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
        if (nb.index[k] < n && disc.on_boundary(nb.index[k]))
          near_boundary[a] = true;
    const double R_wide = std::max(R, 3.0 * s * (1 + 1e-9));
    NeighborList wide;
    if (consistent && R_wide > R)
      wide.build(x, n, R_wide);
    const auto stencil_of = [&](const unsigned int a) -> const NeighborList & {
      return (consistent && R_wide > R && near_boundary[a]) ? wide : nb;
    };

    // Sparsity: the real neighbours in each row's stencil.
    std::vector<unsigned int> row_start(n + 1, 0), col;
    col.reserve(nb.index.size());
    for (unsigned int a = 0; a < n; ++a)
      {
        const auto &list = stencil_of(a);
        for (unsigned int k = list.start[a]; k < list.start[a + 1]; ++k)
          if (list.index[k] < n)
            col.push_back(list.index[k]);
        row_start[a + 1] = col.size();
      }
    matrix.reinit(std::move(row_start), std::move(col));

    // Vector areas once (boundary particles only).
    std::vector<dealii::Tensor<1, dim>> sb(n);
    for (unsigned int b = 0; b < n; ++b)
      if (disc.on_boundary(b))
        sb[b] = disc.vector_area(b);

        // Step 1: the paper's blocks alpha_a [K V_b + Gamma(s_b)] (eq. 15).
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n; ++a)
      for (unsigned int k = matrix.row_start[a]; k < matrix.row_start[a + 1];
           ++k)
        {
          const unsigned int           b = matrix.col[k];
          const dealii::Tensor<1, dim> r = x[a] - x[b];
          double                      *B = matrix.block(k);
          if (r.norm() >= R)
            continue;
          const auto   H     = kernel.hessian(r);
          const double trace = dealii::trace(H);
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              B[i * dim + j] =
                V[b] * ((i == j ? mu * trace : 0.0) + (lambda + mu) * H[i][j]);
          if (disc.on_boundary(b))
            {
              const auto   g  = kernel.gradient(r);
              const double sg = sb[b] * g;
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  B[i * dim + j] += (i == j ? mu * sg : 0.0) +
                                    mu * sb[b][i] * g[j] +
                                    lambda * g[i] * sb[b][j];
            }
          for (unsigned int i = 0; i < dim * dim; ++i)
            B[i] *= alpha[a];
        }
    if (!consistent)
      return;

    // Step 2 (consistent scheme): per row, the minimum-weighted-norm change
    // of each scalar stencil (B_ab)_ik over b that makes the row exact for
    // every quadratic displacement p e_k:
    //   sum_b (B_ab)_ik p(x_b) = [div sigma(p e_k)](x_a)
    //                            - sum_patches W_ab A_p [sigma(p e_k)(x_b)
    //                            n_p]_i,
    // the second term being the traction quadrature that carries the loads
    // (so a quadratic field with its own body force and traction is at
    // rest). Weights W_c of the row's stencil radius localise the change.
    const auto         E  = exponents<dim>();
    constexpr unsigned Nq = n_monomials<dim>;
    reproducing.assign(matrix.n_blocks(), 0.0);
    const auto               &ps = disc.particles();
    std::vector<unsigned int> singular;
#pragma omp parallel for schedule(dynamic, 16)
    for (unsigned int a = 0; a < n; ++a)
      {
        const unsigned int begin = matrix.row_start[a],
                           end   = matrix.row_start[a + 1];
        const double      R_row  = &stencil_of(a) == &wide ? R_wide : R;
        const Kernel<dim> weight(KernelType::cubic_spline, R_row / 2);
        Eigen::Matrix<double, Nq, Nq> M = Eigen::Matrix<double, Nq, Nq>::Zero();
        std::vector<Eigen::Matrix<double, Nq, 1>> q(end - begin);
        std::vector<double>                       w(end - begin);
        for (unsigned int k = begin; k < end; ++k)
          {
            const dealii::Tensor<1, dim> r = (x[matrix.col[k]] - x[a]) / s;
            for (unsigned int m = 0; m < Nq; ++m)
              q[k - begin](m) = monomial<dim>(E[m], r);
            w[k - begin] = weight.value(r.norm() * s) + 1e-3 * weight.value(0);
            M += w[k - begin] * q[k - begin] * q[k - begin].transpose();
          }
        const Eigen::FullPivLU<Eigen::Matrix<double, Nq, Nq>> lu(M);
        if (lu.rank() < int(Nq))
          {
            // Fewer distinct stencil points than quadratic monomials: no
            // correction can make the row exact.
#pragma omp critical
            singular.push_back(a);
            continue;
          }
        // Moving-least-squares weights that reproduce quadratics at x_a:
        // sum_b phi_ab p(x_b) = p(x_a) (used by the consistent filter).
        {
          Eigen::Matrix<double, Nq, 1> e0 =
            Eigen::Matrix<double, Nq, 1>::Zero();
          e0(0)                                 = 1.0;
          const Eigen::Matrix<double, Nq, 1> c0 = lu.solve(e0);
          for (unsigned int k = begin; k < end; ++k)
            reproducing[k] = w[k - begin] * q[k - begin].dot(c0);
        }

        // Targets t_ik(m) of each monomial (unscaled derivatives: 1/s^deg).
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int kk = 0; kk < dim; ++kk)
            {
              Eigen::Matrix<double, Nq, 1> residual;
              for (unsigned int m = 0; m < Nq; ++m)
                {
                  const auto H = monomial_hessian<dim>(E[m]) / (s * s);
                  double     t = (lambda + mu) * H[i][kk] +
                             (i == kk ? mu * dealii::trace(H) : 0.0);
                  // Boundary quadrature of the traction over the kernel
                  // support: sigma(p e_k) n at each patch.
                  for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
                    {
                      const unsigned int b = nb.index[k];
                      if (b >= n || !disc.on_boundary(b))
                        continue;
                      const double W = kernel.value(x[a].distance(x[b]));
                      const auto   g =
                        monomial_gradient<dim>(E[m], (x[b] - x[a]) / s) / s;
                      for (unsigned int p = ps.patch_start[b];
                           p < ps.patch_start[b + 1];
                           ++p)
                        {
                          const auto   nrm = disc.patch_normal(p);
                          const double A   = disc.patch_area()[p];
                          const double sn =
                            lambda * nrm[i] * g[kk] +
                            mu * ((i == kk ? g * nrm : 0.0) + nrm[kk] * g[i]);
                          t -= W * A * sn;
                        }
                    }
                  residual(m) = t;
                }
              for (unsigned int k = begin; k < end; ++k)
                residual -= matrix.block(k)[i * dim + kk] * q[k - begin];
              const Eigen::Matrix<double, Nq, 1> c = lu.solve(residual);
              for (unsigned int k = begin; k < end; ++k)
                matrix.block(k)[i * dim + kk] +=
                  w[k - begin] * q[k - begin].dot(c);
            }
      }
    if (!singular.empty())
      {
        const unsigned int a =
          *std::min_element(singular.begin(), singular.end());
        throw InputError(
          "Scheme = consistent: the moment matrix of particle " +
          std::to_string(a) + " at " + format_point(&x[a][0], dim) +
          " is singular (" + std::to_string(nb.start[a + 1] - nb.start[a]) +
          " particles in its kernel support, radius " +
          format_number(kernel.support_radius()) + ", do not determine the " +
          std::to_string(Nq) +
          " quadratic monomials); increase SPH/Smoothing length so that the "
          "support reaches the diagonal neighbours on the lattice (and "
          "farther with Particle jitter or on an uneven mesh).");
      }
  }

  template class VeryWeakOperator<2>;
  template class VeryWeakOperator<3>;
} // namespace elastosph
