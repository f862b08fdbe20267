#include <elastosph/base/exceptions.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/weak_form_operator.h>

#include <deal.II/base/tensor.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace elastosph
{
  template <int dim>
  WeakFormOperator<dim>::WeakFormOperator(const SPHDiscretization<dim> &disc,
                                          const Material &material)
    : n(disc.n_particles())
    , lambda(material.lame_lambda)
    , mu(material.lame_mu)
  {
    const auto &x      = disc.particles().position;
    const auto &nb     = disc.neighbors();
    const auto &kernel = disc.kernel();
    const auto &V      = disc.volume();

    // The pattern: real neighbours, self included, sorted. Virtual
    // particles carry no displacement and are not part of this scheme.
    starts.assign(n + 1, 0);
    cols.reserve(nb.index.size());
    for (unsigned int a = 0; a < n; ++a)
      {
        const std::size_t begin = cols.size();
        for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
          if (nb.index[k] < n)
            cols.push_back(nb.index[k]);
        std::sort(cols.begin() + begin, cols.end());
        starts[a + 1] = cols.size();
      }

    // Pair data V_b g_ab and the correction B_a = M_a^{-T},
    // M_a = sum_b V_b (x_b - x_a) (x) g_ab.
    q.assign(cols.size() * dim, 0.0);
    B.assign(std::size_t(n) * dim * dim, 0.0);
    P.assign(std::size_t(n) * dim * dim, 0.0);
    std::vector<unsigned int> singular;
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n; ++a)
      {
        dealii::Tensor<2, dim> M;
        for (unsigned int k = starts[a]; k < starts[a + 1]; ++k)
          {
            const unsigned int b = cols[k];
            if (b == a)
              continue;
            const dealii::Tensor<1, dim> g  = kernel.gradient(x[a] - x[b]);
            const dealii::Tensor<1, dim> dx = x[b] - x[a];
            for (unsigned int j = 0; j < dim; ++j)
              q[std::size_t(k) * dim + j] = V[b] * g[j];
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                M[i][j] += V[b] * dx[i] * g[j];
          }
        const double det = dealii::determinant(M);
        if (!(std::abs(det) > 1e-12 * std::pow(M.norm(), dim)))
          {
#pragma omp critical
            singular.push_back(a);
            continue;
          }
        const dealii::Tensor<2, dim> Bt = dealii::transpose(dealii::invert(M));
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            B[std::size_t(a) * dim * dim + i * dim + j] = Bt[i][j];
      }
    if (!singular.empty())
      throw InputError(
        "Scheme = weak form: the gradient correction matrix of particle " +
        std::to_string(*std::min_element(singular.begin(), singular.end())) +
        " is singular (too few neighbours in its support); increase Smoothing "
        "length.");
  }

  template <int dim>
  std::vector<double>
  WeakFormOperator<dim>::gradient(const std::vector<double> &u) const
  {
    std::vector<double> G(std::size_t(n) * dim * dim);
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n; ++a)
      {
        double D[dim * dim] = {};
        for (unsigned int k = starts[a]; k < starts[a + 1]; ++k)
          {
            const double *qk = q.data() + std::size_t(k) * dim;
            const double *ub = u.data() + std::size_t(cols[k]) * dim;
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                D[i * dim + j] += (ub[i] - u[std::size_t(a) * dim + i]) * qk[j];
          }
        const double *Ba = B.data() + std::size_t(a) * dim * dim;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            {
              double s = 0;
              for (unsigned int l = 0; l < dim; ++l)
                s += D[i * dim + l] * Ba[j * dim + l];
              G[std::size_t(a) * dim * dim + i * dim + j] = s;
            }
      }
    return G;
  }

  template <int dim>
  void
  WeakFormOperator<dim>::vmult(std::vector<double>       &dst,
                               const std::vector<double> &src) const
  {
    constexpr unsigned int d2 = dim * dim;
    const unsigned int    *cs = cols.data();
    const unsigned int    *rs = starts.data();
    const double *const    qv = q.data();
    const double *const    Bv = B.data();
    const double *const    u  = src.data();
    double *const          Pv = P.data();
    double *const          y  = dst.data();

    // Pass 1: P_a = sigma_a B_a, grad u = D B^T, D = sum V_b (u_b - u_a) g.
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n; ++a)
      {
        double        D[d2] = {};
        const double *ua    = u + std::size_t(a) * dim;
        for (unsigned int k = rs[a]; k < rs[a + 1]; ++k)
          {
            const double *qk = qv + std::size_t(k) * dim;
            const double *ub = u + std::size_t(cs[k]) * dim;
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                D[i * dim + j] += (ub[i] - ua[i]) * qk[j];
          }
        const double *Ba = Bv + std::size_t(a) * d2;
        double        G[d2];
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            {
              double s = 0;
              for (unsigned int l = 0; l < dim; ++l)
                s += D[i * dim + l] * Ba[j * dim + l];
              G[i * dim + j] = s;
            }
        double tr = 0;
        for (unsigned int i = 0; i < dim; ++i)
          tr += G[i * dim + i];
        double sigma[d2];
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            sigma[i * dim + j] = mu * (G[i * dim + j] + G[j * dim + i]) +
                                 (i == j ? lambda * tr : 0.0);
        double *Pa = Pv + std::size_t(a) * d2;
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            {
              double s = 0;
              for (unsigned int l = 0; l < dim; ++l)
                s += sigma[i * dim + l] * Ba[l * dim + j];
              Pa[i * dim + j] = s;
            }
      }

      // Pass 2: (L u)_c = sum_b (P_b + P_c) V_b g_cb.
#pragma omp parallel for schedule(static)
    for (unsigned int c = 0; c < n; ++c)
      {
        double S[d2] = {}, Q[dim] = {};
        for (unsigned int k = rs[c]; k < rs[c + 1]; ++k)
          {
            const double *qk = qv + std::size_t(k) * dim;
            const double *Pb = Pv + std::size_t(cs[k]) * d2;
            for (unsigned int j = 0; j < dim; ++j)
              Q[j] += qk[j];
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                S[i * dim + j] += Pb[i * dim + j] * qk[j];
          }
        const double *Pc = Pv + std::size_t(c) * d2;
        for (unsigned int i = 0; i < dim; ++i)
          {
            double s = 0;
            for (unsigned int j = 0; j < dim; ++j)
              s += S[i * dim + j] + Pc[i * dim + j] * Q[j];
            y[std::size_t(c) * dim + i] = s;
          }
      }
  }

  template <int dim>
  std::size_t
  WeakFormOperator<dim>::memory_consumption() const
  {
    return sizeof(unsigned int) * (starts.size() + cols.size()) +
           sizeof(double) * (q.size() + B.size() + P.size());
  }

  template class WeakFormOperator<2>;
  template class WeakFormOperator<3>;
} // namespace elastosph
