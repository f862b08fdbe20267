#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/geometry/geometry_parameters.h>

#include <deal.II/base/parameter_handler.h>

#include <cstdlib>

namespace elastosph
{
  void
  GeometryParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    using namespace dealii;
    prm.enter_subsection("Geometry");
    prm.declare_entry("Shape",
                      "box",
                      Patterns::Selection("box|gmsh"),
                      "box: the axis-aligned box between Lower corner and "
                      "Upper corner; its faces get boundary ids 0 (x = "
                      "lower), 1 (x = upper), 2 (y = lower), 3 (y = upper), "
                      "4 (z = lower), 5 (z = upper). gmsh: the mesh in Mesh "
                      "file; its physical surface (3D) or line (2D) tags "
                      "become boundary ids.");
    prm.declare_entry("Lower corner",
                      "-3.5, -3.5, -7",
                      Patterns::Anything(),
                      "Lowest corner of the box, one coordinate per "
                      "dimension, comma-separated (length). 2D box default: "
                      "-3.5, -7.");
    prm.declare_entry("Upper corner",
                      "3.5, 3.5, 0",
                      Patterns::Anything(),
                      "Highest corner of the box (length). 2D box default: "
                      "3.5, 0.");
    prm.declare_entry("Mesh file",
                      "",
                      Patterns::Anything(),
                      "Gmsh .msh file for Shape = gmsh; a relative path is "
                      "taken relative to the scene file's folder (to the "
                      "working directory for a scene read from '-').");
    prm.declare_entry("Particle jitter",
                      "0",
                      Patterns::Anything(),
                      "Random displacement of the SPH particles that are not "
                      "on the boundary, as a fraction of the Particle "
                      "spacing, in [0, 0.45]: each coordinate moves by a "
                      "uniform random amount in [-jitter, jitter] spacing "
                      "(stability experiments, doc/stability.md). Boundary "
                      "and virtual particles stay on the lattice. Shape = "
                      "box only. 0: the exact lattice.");
    prm.declare_entry("Jitter seed",
                      "1",
                      Patterns::Integer(0),
                      "Seed of the Particle jitter: the same seed gives the "
                      "same particles.");
    prm.leave_subsection();
  }

  void
  GeometryParameters::parse_parameters(dealii::ParameterHandler &prm,
                                       const unsigned int        dim)
  {
    prm.enter_subsection("Geometry");
    shape = prm.get("Shape") == "box" ? Shape::box : Shape::gmsh;
    // The corners need dim components only where they are used (a 2D mesh
    // scene need not override their 3D defaults).
    const unsigned int corner_size = shape == Shape::box ? dim : 0;
    lower_corner =
      parse_numbers(prm.get("Lower corner"), "Lower corner", corner_size);
    upper_corner =
      parse_numbers(prm.get("Upper corner"), "Upper corner", corner_size);
    mesh_file              = prm.get("Mesh file");
    const std::string text = prm.get("Particle jitter");
    char             *end  = nullptr;
    jitter                 = std::strtod(text.c_str(), &end);
    // 0.45: two neighbours moving towards each other stay 0.1 s apart, and
    // a particle next to a face stays inside the box.
    if (end == text.c_str() || *end != '\0' || !(jitter >= 0 && jitter <= 0.45))
      throw InputError("Entry 'Particle jitter': '" + text +
                       "' is not allowed; use a fraction of the Particle "
                       "spacing in [0, 0.45].");
    if (jitter > 0 && shape != Shape::box)
      throw InputError("Entry 'Particle jitter': '" + text +
                       "' needs Shape = box (mesh vertices can be closer "
                       "than the Particle spacing); use 0 with Shape = gmsh.");
    jitter_seed = prm.get_integer("Jitter seed");
    prm.leave_subsection();
  }
} // namespace elastosph
