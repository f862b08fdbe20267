#ifndef elastosph_analysis_surface_error_h
#define elastosph_analysis_surface_error_h

#include <elastosph/io/surface_samples.h>

#include <iosfwd>
#include <string>
#include <vector>

namespace elastosph
{
  struct Scene;

  /// SW4's verification measure at one time.
  struct SurfaceErrorRow
  {
    std::string  method;
    double       time     = 0;
    unsigned int n_points = 0; ///< surface points kept
    /// Points closer than this to the load centre are left out (4
    /// resolutions of the method plus the load's half width).
    double exclusion_radius = 0;
    double err_inf          = 0; ///< max |u_z - exact|
    double sol_inf          = 0; ///< max |exact|
    double relative         = 0; ///< err_inf / sol_inf
  };

  /**
   * errInf / solInf of the vertical surface displacement against the exact
   * Lamb solution (analytic::Lamb3D / Lamb2D), as SW4 reports it for its
   * Lamb test: over the free-surface points of @p samples, without those
   * within 4 resolutions (plus the load's half width) of the load centre
   * and those that also lie on a non-free face (the absorbing boundary).
   * The scene must pass is_lamb_problem().
   */
  template <int dim>
  std::vector<SurfaceErrorRow>
  surface_errors(const Scene               &scene,
                 const SurfaceSamples<dim> &samples,
                 const std::string         &method);

  /// `method,time,points,err_inf,sol_inf,rel_error` rows.
  void
  write_surface_error_csv(std::ostream                       &out,
                          const std::vector<SurfaceErrorRow> &rows);
} // namespace elastosph

#endif
