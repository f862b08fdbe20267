#ifndef elastosph_scene_simulation_h
#define elastosph_scene_simulation_h

#include <elastosph/scene/scene.h>

#include <iosfwd>
#include <memory>
#include <string>

namespace elastosph
{
  template <int dim>
  class Domain;

  /**
   * Wires a scene: geometry, the checks that need it, then each selected
   * method, then the comparison against references.
   */
  template <int dim>
  class Simulation
  {
  public:
    explicit Simulation(const Scene &scene);
    ~Simulation();

    /**
     * Build the geometry (and, with @p report_particles, the particles) and
     * check everything that needs them; print a report of the set-up to @p out.
     * With @p stability_guard, refuse the settings of the stability map
     * (doc/stability.md; --analyze, which is there to analyse them, does
     * not). Throws InputError; writes nothing to the output directory.
     * Returns the scene as the run uses it (on a Gmsh mesh with the
     * particles' own spacing).
     */
    const Scene &
    validate(std::ostream &out,
             bool          report_particles = true,
             bool          stability_guard  = true);

    /**
     * After validate(): set each method up as a run would (its operator,
     * time step and bound, loads, receivers) and check that the output
     * directory can be written, without running or writing anything, so
     * that a scene --validate passes is one the run starts.
     */
    void
    set_up_methods(std::ostream &out);

    /// validate(), then run each method and write all outputs.
    void
    run(std::ostream &out);

  private:
    /// The scene; on a Gmsh mesh with the particles' own spacing (validate()).
    Scene                        scene;
    std::unique_ptr<Domain<dim>> domain;
  };

  /// Dispatch on scene.dimension. @p for_analysis: what --analyze needs,
  /// without the particles' report and the stability guard. @p set_up:
  /// then set_up_methods() (--validate; the FEM's needs MPI started).
  /// Returns the scene as a run uses it (Simulation::validate()).
  Scene
  validate_scene(const Scene  &scene,
                 std::ostream &out,
                 bool          for_analysis = false,
                 bool          set_up       = false);
  void
  run_scene(const Scene &scene, std::ostream &out);

  /// Throw the InputError of Output/Directory unless @p directory can take
  /// files: with @p create made (and a file written and removed there),
  /// without it only checked (its first existing parent takes a new folder,
  /// made and removed at once).
  void
  require_writable_directory(const Scene       &scene,
                             const std::string &directory,
                             bool               create);

  /// Whether this process is the first MPI rank; true when MPI was never
  /// started (SPH-only runs do without it; deal.II's this_mpi_process would
  /// call into an uninitialised MPI there).
  bool
  first_rank();
} // namespace elastosph

#endif
