#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/sph_operator.h>
#include <elastosph/sph/summation_by_parts_operator.h>
#include <elastosph/sph/very_weak_operator.h>
#include <elastosph/sph/weak_form_operator.h>
#include <elastosph/time/stable_time_step.h>

#include <algorithm>
#include <stdexcept>

namespace elastosph
{
  template <int dim>
  const std::vector<double> SPHOperator<dim>::no_weights;

  template <int dim>
  const BlockSparseMatrix<dim> &
  SPHOperator<dim>::block_matrix() const
  {
    const auto *M = stored_matrix();
    if (M == nullptr)
      throw std::logic_error("This SPH operator is matrix-free (Scheme = weak "
                             "form or summation by parts) and stores no "
                             "block matrix; use assemble_operator().");
    return *M;
  }

  template <int dim>
  std::unique_ptr<SPHOperator<dim>>
  create_sph_operator(const SPHDiscretization<dim> &disc,
                      const Material               &material)
  {
    if (disc.parameters().scheme == Scheme::weak_form)
      return std::make_unique<WeakFormOperator<dim>>(disc, material);
    if (disc.parameters().scheme == Scheme::summation_by_parts)
      return std::make_unique<SummationByPartsOperator<dim>>(disc, material);
    return std::make_unique<VeryWeakOperator<dim>>(disc, material);
  }

  template <int dim>
  BlockSparseMatrix<dim>
  assemble_operator(const SPHOperator<dim> &op)
  {
    if (const auto *M = op.stored_matrix())
      return *M;
    const unsigned int n  = op.n_particles();
    const auto        &rs = op.row_start();
    const auto        &cs = op.col();

    // The coupling pattern S = pattern^hops, row by row.
    std::vector<unsigned int> start{0}, col, row, next;
    std::vector<unsigned int> mark(n, ~0u);
    for (unsigned int a = 0; a < n; ++a)
      {
        row.assign(1, a);
        mark[a] = a;
        for (unsigned int h = 0; h < op.pattern_hops(); ++h)
          {
            next.clear();
            for (const unsigned int b : row)
              for (unsigned int k = rs[b]; k < rs[b + 1]; ++k)
                if (mark[cs[k]] != a)
                  {
                    mark[cs[k]] = a;
                    next.push_back(cs[k]);
                  }
            row.insert(row.end(), next.begin(), next.end());
          }
        std::sort(row.begin(), row.end());
        col.insert(col.end(), row.begin(), row.end());
        start.push_back(col.size());
      }
    BlockSparseMatrix<dim> M;
    M.reinit(start, col);

    // Transpose: the rows of each column with their block index.
    std::vector<unsigned int> tstart(n + 1, 0), trow(col.size()),
      tblock(col.size());
    for (const unsigned int c : col)
      ++tstart[c + 1];
    for (unsigned int c = 0; c < n; ++c)
      tstart[c + 1] += tstart[c];
    {
      std::vector<unsigned int> fill(tstart.begin(), tstart.end() - 1);
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int k = start[a]; k < start[a + 1]; ++k)
          {
            const unsigned int p = fill[col[k]]++;
            trow[p]              = a;
            tblock[p]            = k;
          }
    }

    // Greedy colouring: columns of one colour share no row.
    std::vector<int>          colour(n, -1);
    std::vector<unsigned int> stamp;
    int                       n_colours = 0;
    for (unsigned int c = 0; c < n; ++c)
      {
        stamp.assign(n_colours + 1, 0);
        for (unsigned int p = tstart[c]; p < tstart[c + 1]; ++p)
          {
            const unsigned int a = trow[p];
            for (unsigned int k = start[a]; k < start[a + 1]; ++k)
              if (colour[col[k]] >= 0)
                stamp[colour[col[k]]] = 1;
          }
        int chosen = 0;
        while (stamp[chosen])
          ++chosen;
        colour[c] = chosen;
        n_colours = std::max(n_colours, chosen + 1);
      }
    std::vector<std::vector<unsigned int>> members(n_colours);
    for (unsigned int c = 0; c < n; ++c)
      members[colour[c]].push_back(c);

    std::vector<double> src(std::size_t(n) * dim), dst(src.size());
    for (const auto &group : members)
      for (unsigned int j = 0; j < dim; ++j)
        {
          std::fill(src.begin(), src.end(), 0.0);
          for (const unsigned int c : group)
            src[std::size_t(c) * dim + j] = 1.0;
          op.vmult(dst, src);
          for (const unsigned int c : group)
            for (unsigned int p = tstart[c]; p < tstart[c + 1]; ++p)
              for (unsigned int i = 0; i < dim; ++i)
                M.block(tblock[p])[i * dim + j] =
                  dst[std::size_t(trow[p]) * dim + i];
        }
    return M;
  }

  template <int dim>
  StepEigenvalue
  stable_step_eigenvalue(const SPHOperator<dim>    &op,
                         const std::vector<double> &volume,
                         const double               density)
  {
    const auto apply = [&op, density](std::vector<double>       &dst,
                                      const std::vector<double> &src) {
      op.vmult(dst, src);
      double *const     d     = dst.data();
      const double      scale = -1.0 / density;
      const std::size_t m     = dst.size();
// clang-format off
#pragma omp parallel for simd schedule(static)
      // clang-format on
      for (std::size_t i = 0; i < m; ++i)
        d[i] *= scale;
    };
    const unsigned int n = op.n_particles() * dim;
    if (!op.volume_symmetric())
      return {largest_eigenvalue(apply, n), false, default_power_iterations};
    std::vector<double> weights(n);
    for (unsigned int a = 0; a < op.n_particles(); ++a)
      for (unsigned int i = 0; i < dim; ++i)
        weights[a * dim + i] = volume[a];
    const auto lanczos = largest_eigenvalue_symmetric(apply, weights);
    return {lanczos.value, true, lanczos.iterations};
  }

  template class SPHOperator<2>;
  template class SPHOperator<3>;
  template std::unique_ptr<SPHOperator<2>>
  create_sph_operator(const SPHDiscretization<2> &, const Material &);
  template std::unique_ptr<SPHOperator<3>>
  create_sph_operator(const SPHDiscretization<3> &, const Material &);
  template BlockSparseMatrix<2>
  assemble_operator(const SPHOperator<2> &);
  template BlockSparseMatrix<3>
  assemble_operator(const SPHOperator<3> &);
  template StepEigenvalue
  stable_step_eigenvalue(const SPHOperator<2> &,
                         const std::vector<double> &,
                         double);
  template StepEigenvalue
  stable_step_eigenvalue(const SPHOperator<3> &,
                         const std::vector<double> &,
                         double);
} // namespace elastosph
