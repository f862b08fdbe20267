#include <elastosph/sph/neighbor_list.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace elastosph
{
  template <int dim>
  void
  NeighborList::build(const std::vector<dealii::Point<dim>> &points,
                      const unsigned int                     n_q,
                      const double                           radius)
  {
    // Uniform grid of cells of size radius over the points' bounding box;
    // particles sorted by cell (counting sort) so each cell is a range.
    dealii::Point<dim> lo = points.front(), hi = points.front();
    for (const auto &p : points)
      for (unsigned int d = 0; d < dim; ++d)
        {
          lo[d] = std::min(lo[d], p[d]);
          hi[d] = std::max(hi[d], p[d]);
        }
    std::array<std::int64_t, dim> n_cells;
    std::int64_t                  total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        n_cells[d] =
          std::max<std::int64_t>(1, std::floor((hi[d] - lo[d]) / radius) + 1);
        total *= n_cells[d];
      }
    const auto cell_of = [&](const dealii::Point<dim>      &p,
                             std::array<std::int64_t, dim> &c) {
      std::int64_t id = 0, stride = 1;
      for (unsigned int d = 0; d < dim; ++d)
        {
          c[d] = std::min<std::int64_t>(n_cells[d] - 1,
                                        std::floor((p[d] - lo[d]) / radius));
          id += c[d] * stride;
          stride *= n_cells[d];
        }
      return id;
    };

    const std::size_t             n = points.size();
    std::vector<std::int64_t>     cell_id(n);
    std::vector<unsigned int>     cell_start(total + 1, 0);
    std::array<std::int64_t, dim> c;
    for (std::size_t i = 0; i < n; ++i)
      {
        cell_id[i] = cell_of(points[i], c);
        ++cell_start[cell_id[i] + 1];
      }
    for (std::int64_t k = 0; k < total; ++k)
      cell_start[k + 1] += cell_start[k];
    std::vector<unsigned int> sorted(n);
    {
      std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        sorted[fill[cell_id[i]]++] = i;
    }

    // Pairs at the radius itself (to rounding) are left out whatever the
    // rounding: on a lattice whose spacing is not a binary fraction (0.1,
    // 0.2) the neighbours at exactly 2 h would come and go with the last
    // bit of their coordinates, and with them rows whose weights do not
    // vanish there (the consistent scheme's corrections): an operator that
    // is not translation invariant, and a symmetric pair that is not.
    const double r2 = radius * radius * (1 - 1e-9);
    // Visit the 3^dim cells around a query; call f(j) for each neighbour.
    const auto for_neighbors = [&](const unsigned int a, auto &&f) {
      std::array<std::int64_t, dim> ca;
      cell_of(points[a], ca);
      const unsigned int n_around = dim == 2 ? 9 : 27;
      for (unsigned int k = 0; k < n_around; ++k)
        {
          std::int64_t id = 0, stride = 1, rest = k;
          bool         valid = true;
          for (unsigned int d = 0; d < dim; ++d)
            {
              const std::int64_t cd = ca[d] + rest % 3 - 1;
              rest /= 3;
              valid = valid && cd >= 0 && cd < n_cells[d];
              id += cd * stride;
              stride *= n_cells[d];
            }
          if (!valid)
            continue;
          for (unsigned int s = cell_start[id]; s < cell_start[id + 1]; ++s)
            if (points[a].distance_square(points[sorted[s]]) < r2)
              f(sorted[s]);
        }
    };

    start.assign(n_q + 1, 0);
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n_q; ++a)
      {
        unsigned int count = 0;
        for_neighbors(a, [&count](unsigned int) { ++count; });
        start[a + 1] = count;
      }
    // The offsets are 32-bit, like the particle indices.
    std::uint64_t total_pairs = 0;
    for (unsigned int a = 0; a < n_q; ++a)
      {
        total_pairs += start[a + 1];
        if (total_pairs > std::numeric_limits<unsigned int>::max())
          throw std::length_error(
            "neighbour list: more than " +
            std::to_string(std::numeric_limits<unsigned int>::max()) +
            " particle pairs within the kernel support (" +
            std::to_string(n_q) +
            " particles); use fewer particles (a larger Particle spacing) "
            "or a smaller Smoothing length.");
        start[a + 1] += start[a];
      }
    index.resize(start[n_q]);
#pragma omp parallel for schedule(static)
    for (unsigned int a = 0; a < n_q; ++a)
      {
        unsigned int pos = start[a];
        for_neighbors(a, [&](unsigned int j) { index[pos++] = j; });
        std::sort(index.begin() + start[a], index.begin() + start[a + 1]);
      }
  }

  template void
  NeighborList::build(const std::vector<dealii::Point<2>> &,
                      unsigned int,
                      double);
  template void
  NeighborList::build(const std::vector<dealii::Point<3>> &,
                      unsigned int,
                      double);
} // namespace elastosph
