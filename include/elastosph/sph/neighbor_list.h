#ifndef elastosph_sph_neighbor_list_h
#define elastosph_sph_neighbor_list_h

#include <deal.II/base/point.h>

#include <vector>

namespace elastosph
{
  /**
   * Neighbours within a radius, in compressed-row form: the neighbours of
   * query particle a are index[start[a] ... start[a+1]), sorted, a itself
   * included. Built once with a uniform cell list (cells of the search
   * radius, O(N) work) since the particles never move.
   */
  class NeighborList
  {
  public:
    /**
     * Lists for the first @p n_queries of @p points against all of them,
     * pairs with distance < @p radius (less a relative 1e-9, so that
     * pairs at the radius are out whatever the rounding of their
     * coordinates).
     */
    template <int dim>
    void
    build(const std::vector<dealii::Point<dim>> &points,
          unsigned int                           n_queries,
          double                                 radius);

    unsigned int
    n_queries() const
    {
      return start.empty() ? 0 : start.size() - 1;
    }
    unsigned int
    n_neighbors(const unsigned int a) const
    {
      return start[a + 1] - start[a];
    }

    std::vector<unsigned int> start;
    std::vector<unsigned int> index;
  };
} // namespace elastosph

#endif
