#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analytic/lamb_2d.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/boundary/damping_layer.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

namespace elastosph
{
  bool
  is_lamb_problem(const Scene &scene, std::string *why)
  {
    const auto fail = [why](const std::string &reason) {
      if (why)
        *why = reason;
      return false;
    };
    const unsigned int dim = scene.dimension;
    const int          top = 2 * dim - 1;
    if (scene.geometry.shape != Shape::box)
      return fail("the domain is not a box");
    if (!scene.surface_load.active())
      return fail("there is no surface load");
    if (scene.surface_load.boundary_id != top)
      return fail("the surface load is not on the top face (id " +
                  std::to_string(top) + ")");
    if (scene.surface_load.half_width > 0)
      for (unsigned int d = 0; d + 1 < dim; ++d)
        {
          const double c   = scene.surface_load.center[d];
          const double l   = scene.surface_load.half_width;
          const double lo  = scene.geometry.lower_corner[d];
          const double hi  = scene.geometry.upper_corner[d];
          const double tol = 1e-9 * (hi - lo);
          if (c - l < lo - tol || c + l > hi + tol)
            return fail("the loaded square reaches past the top face");
        }
    if (!scene.traction.boundary_ids.empty() ||
        !scene.boundary.fixed_ids.empty())
      return fail("there are other tractions or fixed boundaries");
    return true;
  }

  bool
  lamb_reference_applies(const Scene &scene, std::string *why)
  {
    if (!is_lamb_problem(scene, why))
      return false;
    for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
      if (on_lamb_surface(scene, r))
        return true;
    if (why)
      *why = scene.receivers.points.empty()
               ? "there are no receivers"
               : "no receiver is on the free surface";
    return false;
  }

  bool
  on_lamb_surface(const Scene &scene, const unsigned int r)
  {
    const unsigned int dim   = scene.dimension;
    const double       z_top = scene.geometry.upper_corner[dim - 1];
    return std::abs(scene.receivers.points[r][dim - 1] - z_top) <=
           1e-9 * (1 + std::abs(z_top));
  }

  template <int dim>
  bool
  on_box_side(const Scene &scene, const dealii::Point<dim> &p)
  {
    if (scene.geometry.shape != Shape::box)
      return false;
    const auto  &lower = scene.geometry.lower_corner;
    const auto  &upper = scene.geometry.upper_corner;
    const double size  = std::abs(upper[0] - lower[0]);
    for (unsigned int d = 0; d + 1 < dim; ++d)
      if (std::abs(p[d] - lower[d]) < 1e-9 * size ||
          std::abs(p[d] - upper[d]) < 1e-9 * size)
        return true;
    return false;
  }

  template <int dim>
  std::vector<std::string>
  exact_reference_gaps(const Scene &scene)
  {
    std::vector<std::string>           gaps(scene.receivers.points.size());
    std::unique_ptr<Domain<dim>>       domain;
    std::unique_ptr<DampingLayer<dim>> layer;
    if (scene.boundary.damping_layer_width > 0)
      {
        domain = std::make_unique<Domain<dim>>(scene);
        layer  = std::make_unique<DampingLayer<dim>>(scene, *domain);
      }
    for (unsigned int r = 0; r < gaps.size(); ++r)
      {
        dealii::Point<dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = scene.receivers.points[r][d];
        if (!on_lamb_surface(scene, r))
          gaps[r] = "not on the free surface";
        else if (on_box_side(scene, x))
          // The window would end at its direct P arrival (its mirror image
          // in that face is itself): errors of 10-40 at (4, 0) in 2D.
          gaps[r] = "on the edge of the top face, where another face meets it";
        else if (layer && layer->coefficient(x) > 0)
          gaps[r] = "in the damping layer, which damps its motion";
      }
    return gaps;
  }

  analytic::Material
  lamb_material(const Scene &scene)
  {
    return {scene.material.density,
            scene.material.lame_lambda,
            scene.material.lame_mu};
  }

  analytic::SurfaceLoad
  lamb_load(const Scene &scene)
  {
    analytic::SurfaceLoad load;
    load.centre[0] = scene.surface_load.center[0];
    if (scene.dimension == 3)
      load.centre[1] = scene.surface_load.center[1];
    load.half_width  = scene.surface_load.half_width;
    load.amplitude   = scene.surface_load.amplitude;
    std::string name = scene.surface_load.time_function;
    std::replace(name.begin(), name.end(), ' ', '_');
    load.time_function = analytic::parse_time_function(name);
    load.duration      = scene.surface_load.pulse_duration;
    return load;
  }

  template <int dim>
  ReceiverSeries<dim>
  lamb_reference(const Scene &scene, const std::vector<double> &times)
  {
    const analytic::Material    material = lamb_material(scene);
    const analytic::SurfaceLoad load     = lamb_load(scene);

    std::vector<dealii::Point<dim>> points;
    std::vector<analytic::Trace>    traces;
    const double nan  = std::numeric_limits<double>::quiet_NaN();
    const auto   gaps = exact_reference_gaps<dim>(scene);
    for (unsigned int r = 0; r < scene.receivers.points.size(); ++r)
      {
        const auto        &p = scene.receivers.points[r];
        dealii::Point<dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = p[d];
        points.push_back(x);
        // Below the surface, at its edges and in a damping layer the
        // half-space solution is not the reference: NaN there.
        if (!gaps[r].empty())
          {
            analytic::Trace none;
            none.time = times;
            none.displacement_z.assign(times.size(), nan);
            none.velocity_z.assign(times.size(), nan);
            traces.push_back(none);
          }
        else
          traces.push_back(
            dim == 3 ? analytic::Lamb3D(material, load).trace(p[0], p[1], times)
                     : analytic::Lamb2D(material, load).trace(p[0], times));
      }
    ReceiverSeries<dim> ref(points);
    for (unsigned int k = 0; k < times.size(); ++k)
      {
        std::vector<dealii::Tensor<1, dim>> u(points.size()), v(points.size());
        for (unsigned int r = 0; r < points.size(); ++r)
          {
            for (unsigned int d = 0; d + 1 < dim; ++d)
              u[r][d] = v[r][d] = nan;
            u[r][dim - 1] = traces[r].displacement_z[k];
            v[r][dim - 1] = traces[r].velocity_z[k];
          }
        ref.add_sample(times[k], u, v);
      }
    return ref;
  }

  template <int dim>
  ReceiverSeries<dim>
  resample(const ReceiverSeries<dim> &series, const std::vector<double> &times)
  {
    // Cubic Lagrange interpolation through the four samples around each
    // time (one-sided at the ends; linear for fewer than four samples).
    // Linear interpolation would be a second-order measurement error: at
    // the step of the Lamb scene at spacing 0.0625 (dt = 0.033) it alone
    // is 0.0017 / 0.0019 of v_z at the two receivers, as large as the
    // scheme's error; the cubic one 1e-5 (doc/benchmarks.md).
    ReceiverSeries<dim> out(series.positions());
    const auto         &t = series.times();
    const unsigned int  n = t.size(), width = std::min(n, 4u);
    unsigned int        j = 0;
    for (const double tk_in : times)
      {
        const double tk =
          n == 0 ? tk_in : std::clamp(tk_in, t.front(), t.back());
        while (j + 2 < n && t[j + 1] < tk)
          ++j;
        const unsigned int first =
          std::min(j > 0 ? j - 1 : 0u, n > width ? n - width : 0u);
        std::array<double, 4> w{{0, 0, 0, 0}};
        for (unsigned int a = 0; a < width; ++a)
          {
            w[a] = 1;
            for (unsigned int b = 0; b < width; ++b)
              if (b != a)
                w[a] *= (tk - t[first + b]) / (t[first + a] - t[first + b]);
          }
        std::vector<dealii::Tensor<1, dim>> u(series.n_receivers()),
          v(series.n_receivers());
        for (unsigned int r = 0; r < series.n_receivers(); ++r)
          for (unsigned int a = 0; a < width; ++a)
            {
              u[r] += w[a] * series.displacement(r, first + a);
              v[r] += w[a] * series.velocity(r, first + a);
            }
        out.add_sample(tk_in, u, v);
      }
    return out;
  }

  double
  error_window_end(const Scene       &scene,
                   const unsigned int r,
                   const bool         between_methods)
  {
    // The traces end at End time, so does every window. Two methods model
    // the same box, reflections included: their difference is measured
    // over the whole run. Against the half space's exact solution the
    // window ends at the first reflection; without a surface load there is
    // no source to time one from, and on a Gmsh mesh no box face to reflect
    // at (its corners are not the domain's).
    double t_end = scene.time.end_time;
    if (scene.receivers.error_window_end > 0)
      t_end = std::min(t_end, scene.receivers.error_window_end);
    else if (!between_methods && scene.surface_load.active() &&
             scene.geometry.shape == Shape::box)
      t_end =
        std::min(t_end,
                 analysis::first_reflection_time(scene.material.p_wave_speed(),
                                                 scene.surface_load.center,
                                                 scene.receivers.points[r],
                                                 scene.geometry.lower_corner,
                                                 scene.geometry.upper_corner));
    return t_end;
  }

  bool
  error_window_holds_samples(const Scene               &scene,
                             const unsigned int         r,
                             const std::vector<double> &times,
                             const bool                 between_methods)
  {
    const double t_end = error_window_end(scene, r, between_methods);
    return std::count_if(times.begin(), times.end(), [&](const double t) {
             return t >= 0 && t <= t_end;
           }) >= 2;
  }

  template <int dim>
  std::vector<analysis::ErrorRow>
  compare_traces(const Scene               &scene,
                 const ReceiverSeries<dim> &reference,
                 const ReceiverSeries<dim> &computed_series,
                 const std::string         &method_name,
                 const bool                 between_methods)
  {
    const auto  computed = resample(computed_series, reference.times());
    const char *axes     = "xyz";
    std::vector<analysis::ErrorRow> rows;
    // The largest reference value of the run (displacement, velocity): a
    // reference below 1e-6 of it over a window is round-off or a precursor
    // (FEM's 1e-22 ahead of the first arrival gave relative errors of 4e15),
    // and its relative error is undefined (NaN), not a number to read.
    std::array<double, 2> run_peak{{0, 0}};
    for (unsigned int r = 0; r < reference.n_receivers(); ++r)
      for (unsigned int d = 0; d < dim; ++d)
        for (const bool velocity : {false, true})
          for (const double x : velocity ? reference.velocity_trace(r, d)
                                         : reference.displacement_trace(r, d))
            if (std::isfinite(x))
              run_peak[velocity] = std::max(run_peak[velocity], std::abs(x));
    for (unsigned int r = 0; r < computed.n_receivers(); ++r)
      {
        // No reference at this receiver (below the free surface): no error.
        const auto vertical = reference.velocity_trace(r, dim - 1);
        if (std::all_of(vertical.begin(), vertical.end(), [](const double x) {
              return std::isnan(x);
            }))
          continue;
        // A window of fewer than two samples has no error (the caller
        // says so, error_window_holds_samples()).
        const double t_end = error_window_end(scene, r, between_methods);
        if (!error_window_holds_samples(scene,
                                        r,
                                        reference.times(),
                                        between_methods))
          continue;
        // The exact solution has the vertical component only; two methods
        // are compared in every one that moves (a load on a side face moves
        // the receivers mostly sideways; one that is zero by symmetry, the
        // horizontal ones at a centred load's centre, holds round-off, whose
        // relative difference is noise).
        const auto largest = [&](const std::vector<double> &x) {
          double m = 0;
          for (const double y : x)
            m = std::max(m, std::fabs(y));
          return m;
        };
        std::array<double, 2> peak{{0, 0}};
        for (unsigned int d = 0; d < dim; ++d)
          {
            peak[0] =
              std::max(peak[0], largest(reference.displacement_trace(r, d)));
            peak[1] =
              std::max(peak[1], largest(reference.velocity_trace(r, d)));
          }
        for (unsigned int d = between_methods ? 0 : dim - 1; d < dim; ++d)
          for (const bool velocity : {false, true})
            {
              const auto ref = velocity ? reference.velocity_trace(r, d)
                                        : reference.displacement_trace(r, d);
              if (between_methods && d + 1 < dim &&
                  !(largest(ref) > 1e-6 * peak[velocity]))
                continue;
              const auto         cmp = velocity ? computed.velocity_trace(r, d)
                                                : computed.displacement_trace(r, d);
              const auto         m = analysis::compare_traces(reference.times(),
                                                      ref,
                                                      cmp,
                                                      0.0,
                                                      t_end);
              analysis::ErrorRow row;
              row.method         = method_name;
              row.receiver       = std::to_string(r);
              row.component      = std::string(velocity ? "v" : "u") + axes[d];
              row.rel_l2         = m.rel_l2;
              row.rel_max        = m.rel_max;
              row.time_shift     = m.time_shift;
              row.correlation    = m.correlation;
              row.window_start   = 0.0;
              row.window_end     = t_end;
              double window_peak = 0;
              for (std::size_t k = 0; k < ref.size(); ++k)
                if (reference.times()[k] <= t_end)
                  window_peak = std::max(window_peak, std::abs(ref[k]));
              if (window_peak > 0 && window_peak <= 1e-6 * run_peak[velocity])
                row.rel_l2 = row.rel_max = row.time_shift = row.correlation =
                  std::numeric_limits<double>::quiet_NaN();
              rows.push_back(row);
            }
      }
    return rows;
  }

#define ELASTOSPH_INSTANTIATE(dim)                                            \
  template bool on_box_side<dim>(const Scene &, const dealii::Point<dim> &);  \
  template std::vector<std::string> exact_reference_gaps<dim>(const Scene &); \
  template ReceiverSeries<dim>      lamb_reference<dim>(                      \
    const Scene &,                                                       \
    const std::vector<double> &);                                        \
  template ReceiverSeries<dim> resample<dim>(const ReceiverSeries<dim> &,     \
                                             const std::vector<double> &);    \
  template std::vector<analysis::ErrorRow> compare_traces<dim>(               \
    const Scene &,                                                            \
    const ReceiverSeries<dim> &,                                              \
    const ReceiverSeries<dim> &,                                              \
    const std::string &,                                                      \
    bool);
  ELASTOSPH_INSTANTIATE(2)
  ELASTOSPH_INSTANTIATE(3)
#undef ELASTOSPH_INSTANTIATE
} // namespace elastosph
