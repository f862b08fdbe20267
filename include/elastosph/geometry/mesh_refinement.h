#ifndef elastosph_geometry_mesh_refinement_h
#define elastosph_geometry_mesh_refinement_h

#include <algorithm>
#include <cmath>

namespace elastosph
{
  /// The most cells a Gmsh mesh is refined to (the SPH's particles are its
  /// vertices, the FEM's cells its cells).
  constexpr double max_refined_cells = 2e7;

  /// What global refinement of a mesh takes to bring its edges down to a
  /// size (plan_global_refinement()).
  struct GlobalRefinement
  {
    /// Refinements needed.
    unsigned int levels = 0;
    /// Cells after them.
    double cells = 0;
    /// The finest longest edge within max_refined_cells.
    double finest = 0;

    bool
    too_many_cells() const
    {
      return cells > max_refined_cells;
    }
  };

  /// The plan for a mesh of @p n_cells cells with longest edge @p longest
  /// to reach edges of at most @p size (relative @p tolerance), predicted
  /// before any memory is spent: each level halves the edges of straight
  /// cells and multiplies the cells by 2^dim (the refinement loops check
  /// curved cells).
  inline GlobalRefinement
  plan_global_refinement(const double       longest,
                         const double       n_cells,
                         const double       size,
                         const unsigned int dim,
                         const double       tolerance)
  {
    GlobalRefinement plan;
    while (longest / std::ldexp(1., plan.levels) > size * (1 + tolerance))
      ++plan.levels;
    plan.cells = n_cells * std::ldexp(1., dim * plan.levels);
    const double allowed =
      std::max(0., std::floor(std::log2(max_refined_cells / n_cells) / dim));
    plan.finest = longest / std::ldexp(1., static_cast<int>(allowed));
    return plan;
  }
} // namespace elastosph

#endif
