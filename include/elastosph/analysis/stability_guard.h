#ifndef elastosph_analysis_stability_guard_h
#define elastosph_analysis_stability_guard_h

#include <elastosph/boundary/boundary_parameters.h>

#include <iosfwd>
#include <vector>

namespace elastosph
{
  struct Scene;

  /**
   * The program's protection from the stability map (doc/stability.md,
   * sections 4-6), for the SPH settings of @p scene whose boundary has the
   * faces of kinds @p face_kinds. Settings that the map finds growing
   * whatever the time step are refused (Scene::fail, naming the entry, the
   * cause and the measured growth rate) unless SPH / Allow unstable
   * settings = true; settings that grow only on some boxes get a warning on
   * @p out. Called by Simulation::validate, so by --validate and before a
   * run (not by --analyze, which must be able to analyse them).
   */
  void
  check_sph_stability(const Scene                     &scene,
                      const std::vector<BoundaryKind> &face_kinds,
                      std::ostream                    &out);
} // namespace elastosph

#endif
