#ifndef elastosph_analysis_error_measures_h
#define elastosph_analysis_error_measures_h

#include <iosfwd>
#include <string>
#include <vector>

/**
 * Error measures of a computed receiver trace against a reference trace
 * sampled at the same times t_i, over a window [t0, t1] (the samples with
 * t0 <= t_i <= t1; integrals by the trapezoidal rule over those samples).
 */
namespace elastosph::analysis
{
  /// The four measures of one comparison.
  struct TraceComparison
  {
    double rel_l2     = 0.0; ///< sqrt(int (c-r)^2 / int r^2)
    double rel_max    = 0.0; ///< max|c - r| / max|r|
    double time_shift = 0.0; ///< lag of the cross-correlation peak; > 0: c late
    double correlation = 0.0; ///< int c r / sqrt(int c^2 int r^2) (zero lag)
  };

  /// Relative L2 error; throws std::invalid_argument on size mismatch or an
  /// empty window; infinity if the reference vanishes on the window.
  double
  relative_l2_error(const std::vector<double> &t,
                    const std::vector<double> &reference,
                    const std::vector<double> &computed,
                    double                     t0,
                    double                     t1);

  /// Relative max error over the window.
  double
  relative_max_error(const std::vector<double> &t,
                     const std::vector<double> &reference,
                     const std::vector<double> &computed,
                     double                     t0,
                     double                     t1);

  /**
   * Time shift at the peak of the cross-correlation
   *   C(k) = sum_i c(t_{i+k}) r(t_i)   (both restricted to the window),
   * refined below one sample by a parabola through the peak and its two
   * neighbours. Positive: the computed trace arrives later. Needs (nearly)
   * uniform sampling (relative deviation of the steps < 1e-6, else throws).
   * NaN when either trace is zero over the whole window.
   */
  double
  time_shift(const std::vector<double> &t,
             const std::vector<double> &reference,
             const std::vector<double> &computed,
             double                     t0,
             double                     t1);

  /// Normalised cross-correlation at zero lag (1 for proportional traces
  /// with a positive factor).
  double
  correlation_coefficient(const std::vector<double> &t,
                          const std::vector<double> &reference,
                          const std::vector<double> &computed,
                          double                     t0,
                          double                     t1);

  /// All four measures.
  TraceComparison
  compare_traces(const std::vector<double> &t,
                 const std::vector<double> &reference,
                 const std::vector<double> &computed,
                 double                     t0,
                 double                     t1);

  /**
   * Earliest time a P wave from @p source can reach @p receiver after one
   * reflection from a reflecting face of the box [lo, hi] (2 or 3 dims):
   *   min over reflecting faces |source - mirror_face(receiver)| / c_p,
   * the specular path, which for points inside a box always hits the face.
   * @p reflecting lists the faces in the order -x, +x, -y, +y[, -z, +z];
   * empty means all faces except the top one (+y in 2D, +z in 3D: the free
   * surface). Returns +infinity if no face reflects.
   */
  double
  first_reflection_time(double                     c_p,
                        const std::vector<double> &source,
                        const std::vector<double> &receiver,
                        const std::vector<double> &lo,
                        const std::vector<double> &hi,
                        const std::vector<bool>   &reflecting = {});

  /// One line of errors.csv.
  struct ErrorRow
  {
    std::string method;
    std::string receiver;
    std::string component;
    double      rel_l2       = 0.0;
    double      rel_max      = 0.0;
    double      time_shift   = 0.0;
    double      correlation  = 0.0;
    double      window_start = 0.0;
    double      window_end   = 0.0;
  };

  /// "method,receiver,component,rel_l2,rel_max,time_shift,correlation,
  /// window_start,window_end"
  std::string
  error_csv_header();

  /// Header line and one line per row (full double precision; names with
  /// commas or quotes are quoted as in RFC 4180).
  void
  write_error_csv(std::ostream &out, const std::vector<ErrorRow> &rows);
} // namespace elastosph::analysis

#endif
