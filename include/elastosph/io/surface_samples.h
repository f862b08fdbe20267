#ifndef elastosph_io_surface_samples_h
#define elastosph_io_surface_samples_h

#include <deal.II/base/point.h>

#include <string>
#include <vector>

namespace elastosph
{
  /**
   * The vertical displacement of every free-surface point (particles or FEM
   * nodes) at a few times (`Receivers/Surface times`): the data of SW4's
   * surface max-norm error.
   */
  template <int dim>
  struct SurfaceSamples
  {
    std::vector<dealii::Point<dim>> points;
    std::vector<double>             times;
    /// u_z (the last component) at times[k], points[i]: values[k * n + i].
    std::vector<double> values;
    /// The method's point distance (SPH: spacing; FEM: cell size / degree).
    double resolution = 0;

    bool
    empty() const
    {
      return times.empty();
    }

    /// Write `t,x,y[,z],u_vertical` rows to @p file_name.
    void
    write_csv(const std::string &file_name) const;
  };
} // namespace elastosph

#endif
