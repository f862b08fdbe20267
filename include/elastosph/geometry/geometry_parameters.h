#ifndef elastosph_geometry_geometry_parameters_h
#define elastosph_geometry_geometry_parameters_h

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// How the domain is described.
  enum class Shape
  {
    box,
    gmsh
  };

  /**
   * The `Geometry` section: an axis-aligned box or a Gmsh mesh whose
   * physical tags become boundary ids.
   */
  struct GeometryParameters
  {
    Shape               shape = Shape::box;
    std::vector<double> lower_corner;
    std::vector<double> upper_corner;
    std::string         mesh_file;
    /// Random displacement of the particles off the boundary, as a
    /// fraction of the Particle spacing (0: the exact lattice).
    double       jitter      = 0;
    unsigned int jitter_seed = 1; ///< seed of the jitter (deterministic)

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    /// Reads the section; corners must have @p dim components.
    void
    parse_parameters(dealii::ParameterHandler &prm, unsigned int dim);
  };
} // namespace elastosph

#endif
