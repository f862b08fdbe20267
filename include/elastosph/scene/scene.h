#ifndef elastosph_scene_scene_h
#define elastosph_scene_scene_h

#include <elastosph/base/material.h>
#include <elastosph/boundary/boundary_parameters.h>
#include <elastosph/fem/fem_parameters.h>
#include <elastosph/geometry/geometry_parameters.h>
#include <elastosph/io/output_parameters.h>
#include <elastosph/sph/sph_parameters.h>
#include <elastosph/time/time_parameters.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace elastosph
{
  /**
   * The text of a scene file, kept to point messages at the line where an
   * entry was set.
   */
  class SceneSource
  {
  public:
    SceneSource() = default;
    /// @p own_lines: the file's own lines, those after them were appended
    /// (a benchmark configuration's overrides); 0: all are the file's.
    SceneSource(std::string   name,
                std::string   text,
                unsigned long own_lines = 0);

    const std::string &
    name() const
    {
      return file_name;
    }
    const std::string &
    text() const
    {
      return content;
    }

    /**
     * "file:line" of the last `set @p entry` inside @p subsection (empty for
     * the top level, nested sections joined by '/'), or "file" with "(default
     * value)" when the entry is never set; an appended line is quoted
     * instead (line_place()).
     */
    std::string
    where(const std::string &subsection, const std::string &entry) const;

    /// The line of the last `set @p entry` inside @p subsection (as for
    /// where()), 0 when the entry is never set.
    unsigned int
    line(const std::string &subsection, const std::string &entry) const;

  private:
    std::string   file_name;
    std::string   content;
    unsigned long own_lines = 0;
  };

  /**
   * A scene: everything one `.prm` file says. Each section is declared and
   * parsed by the struct of the area that uses it.
   */
  struct Scene
  {
    unsigned int dimension = 3;
    bool         run_sph   = true;
    bool         run_fem   = false;
    SceneSource  source;

    Material              material;
    GeometryParameters    geometry;
    SPHParameters         sph;
    FEMParameters         fem;
    BoundaryParameters    boundary;
    SurfaceLoadParameters surface_load;
    TractionParameters    traction;
    TimeParameters        time;
    ReceiverParameters    receivers;
    OutputParameters      output;

    /// Declare every section and entry.
    static void
    declare_parameters(dealii::ParameterHandler &prm);

    /// Read all sections and check what can be checked without geometry.
    void
    parse_parameters(dealii::ParameterHandler &prm);

    /// The damping layer against the geometry and the boundary ids.
    void
    check_damping_layer() const;

    /// Path of the mesh file, resolved relative to the scene file's folder.
    std::string
    mesh_path() const;

    /// Throw an InputError for @p entry of @p subsection with @p what.
    [[noreturn]] void
    fail(const std::string &subsection,
         const std::string &entry,
         const std::string &what) const;

    /**
     * The longest time step that still samples the surface load's pulse:
     * Pulse duration / 4 (infinity without a load). Both methods cap their
     * automatic step there; an explicit Time step above it is refused here
     * unless Force time step is set.
     */
    double
    pulse_step_limit() const;
  };

  /**
   * Read and check a scene from @p file_name ("-" reads standard input).
   * Every problem throws an InputError naming the file, line, entry, value
   * and what is allowed. @p extra_lines are parsed after the file (command
   * line overrides).
   */
  Scene
  read_scene(const std::string &file_name, const std::string &extra_lines = "");

  /// Read a scene from a string (tests, scripts).
  Scene
  read_scene_from_string(const std::string &text,
                         const std::string &name = "scene");

  /**
   * The text of the scene file @p file_name ("-": all of standard input),
   * unparsed (under MPI only the first rank can read standard input: the
   * program broadcasts what it read). @p kind names the file in the
   * messages ("scene", "sweep").
   */
  std::string
  read_scene_text(const std::string &file_name,
                  const std::string &kind = "scene");

  /// The name messages give the scene @p file_name ("-": "<stdin>").
  std::string
  scene_display_name(const std::string &file_name);

  /// Write every parameter with default and documentation in .prm form.
  void
  print_parameters(std::ostream &out);
} // namespace elastosph

#endif
