#ifndef elastosph_analysis_lamb_reference_h
#define elastosph_analysis_lamb_reference_h

#include <elastosph/analysis/error_measures.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/io/receiver_series.h>

#include <string>
#include <vector>

namespace elastosph
{
  struct Scene;

  /**
   * Is the scene Lamb's problem? It is when the domain is a box and the
   * surface load acts on its top face (id 5 in 3D, 3 in 2D; z resp. y up)
   * with no other traction or fixed boundary. Otherwise @p why says what
   * is missing.
   */
  bool
  is_lamb_problem(const Scene &scene, std::string *why = nullptr);

  /**
   * Do the scene's receivers have Lamb's problem as their exact reference?
   * They do when is_lamb_problem() and some receiver lies on the top face
   * (the others get no reference: on_lamb_surface()). Otherwise @p why says
   * what is missing.
   */
  bool
  lamb_reference_applies(const Scene &scene, std::string *why = nullptr);

  /// Whether receiver @p r lies on the top face, where the exact solution
  /// is known.
  bool
  on_lamb_surface(const Scene &scene, unsigned int r);

  /// Whether @p p lies on a side face of the scene's box (a coordinate
  /// but the vertical one at the box's bounds, relative 1e-9 of its x side):
  /// on the top face's edges the half-space solution is not the reference.
  /// False for a mesh.
  template <int dim>
  bool
  on_box_side(const Scene &scene, const dealii::Point<dim> &p);

  /**
   * Per receiver, why the half-space solution is not its reference: empty
   * where it is (on the top face, off its edges, outside a damping layer),
   * else "not on the free surface", "on the edge of the top face, where
   * another face meets it" or "in the damping layer, which damps its
   * motion". Those receivers get no exact trace and no error.
   */
  template <int dim>
  std::vector<std::string>
  exact_reference_gaps(const Scene &scene);

  /// The scene's material and surface load in analytic:: terms.
  analytic::Material
  lamb_material(const Scene &scene);
  analytic::SurfaceLoad
  lamb_load(const Scene &scene);

  /**
   * The exact vertical surface displacement and velocity (analytic::Lamb3D
   * or Lamb2D) at the scene's receivers and @p times. Horizontal
   * components are not available and are NaN.
   */
  template <int dim>
  ReceiverSeries<dim>
  lamb_reference(const Scene &scene, const std::vector<double> &times);

  /// @p series interpolated to @p times by cubic Lagrange interpolation
  /// through the four nearest samples (held constant outside its time
  /// range).
  template <int dim>
  ReceiverSeries<dim>
  resample(const ReceiverSeries<dim> &series, const std::vector<double> &times);

  /// The end of receiver @p r's error window (see compare_traces()).
  double
  error_window_end(const Scene &scene,
                   unsigned int r,
                   bool         between_methods = false);

  /// Whether that window holds two or more of @p times (else the receiver
  /// has no error: compare_traces() leaves it out).
  bool
  error_window_holds_samples(const Scene               &scene,
                             unsigned int               r,
                             const std::vector<double> &times,
                             bool between_methods = false);

  /**
   * Error rows of @p computed against @p reference (same receivers; the
   * computed series is resampled to the reference times) for the vertical
   * displacement and velocity of each receiver, over the window [0, t_end]
   * with t_end the scene's `Error window end` or, when 0, the arrival of
   * a P wave from the load's centre reflected once at a non-free face
   * (capped at the end time). From the nearest edge of a patch load the
   * reflection arrives up to half width x sqrt(2) / c_p earlier; the
   * window may hold that much reflected P (doc/benchmarks.md: 0.29 at
   * (2, 0, 0) on the Lamb scene). Receivers whose window holds fewer than
   * two reference times get no rows. With @p between_methods (@p reference
   * is another method's series) every component is compared, over
   * [0, Error window end] or the whole run: both methods model the same
   * box, its reflections included.
   */
  template <int dim>
  std::vector<analysis::ErrorRow>
  compare_traces(const Scene               &scene,
                 const ReceiverSeries<dim> &reference,
                 const ReceiverSeries<dim> &computed,
                 const std::string         &method_name,
                 bool                       between_methods = false);
} // namespace elastosph

#endif
