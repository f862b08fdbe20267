#include <elastosph/analysis/lamb_reference.h>
#include <elastosph/analysis/surface_error.h>
#include <elastosph/analytic/lamb_2d.h>
#include <elastosph/analytic/lamb_3d.h>
#include <elastosph/boundary/damping_layer.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <optional>
#include <ostream>

namespace elastosph
{
  template <int dim>
  std::vector<SurfaceErrorRow>
  surface_errors(const Scene               &scene,
                 const SurfaceSamples<dim> &samples,
                 const std::string         &method)
  {
    const analytic::Material    material = lamb_material(scene);
    const analytic::SurfaceLoad load     = lamb_load(scene);
    // Only the solution of this dimension is built.
    std::optional<analytic::Lamb3D> lamb3;
    std::optional<analytic::Lamb2D> lamb2;
    if (dim == 3)
      lamb3.emplace(material, load);
    else
      lamb2.emplace(material, load);

    // Kept points: on the loaded top face (a free bottom is sampled too,
    // but Lamb's solution is the top's), away from the load, off the other
    // (absorbing) faces and outside a damping layer (its motion is damped,
    // not the solid's).
    const auto  &lower = scene.geometry.lower_corner;
    const auto  &upper = scene.geometry.upper_corner;
    const double size  = std::abs(upper[0] - lower[0]);
    const double exclusion =
      4 * samples.resolution + scene.surface_load.half_width;
    const Domain<dim>         domain(scene);
    const DampingLayer<dim>   layer(scene, domain);
    std::vector<unsigned int> kept;
    for (unsigned int i = 0; i < samples.points.size(); ++i)
      {
        const auto &p  = samples.points[i];
        double      r2 = 0;
        for (unsigned int d = 0; d + 1 < dim; ++d)
          r2 += std::pow(p[d] - scene.surface_load.center[d], 2);
        const bool on_top =
          std::abs(p[dim - 1] - upper[dim - 1]) <=
          1e-9 * std::max(size, std::abs(upper[dim - 1] - lower[dim - 1]));
        if (on_top && !on_box_side(scene, p) && std::sqrt(r2) >= exclusion &&
            !(layer.coefficient(p) > 0))
          kept.push_back(i);
      }

    std::vector<SurfaceErrorRow> rows;
    const std::size_t            n = samples.points.size();
    for (unsigned int k = 0; k < samples.times.size(); ++k)
      {
        const double t = samples.times[k];
        // The exact field is symmetric in x and y about the load centre
        // (square patch or point): evaluated once per (|dx|, |dy|) pair,
        // the pairs in parallel (thousands of quadratures on a fine
        // surface: seconds each way).
        std::map<std::pair<long, long>, unsigned int> index;
        std::vector<std::pair<double, double>>        offsets; // (max, min)
        std::vector<unsigned int>                     of_point;
        for (const unsigned int i : kept)
          {
            const auto  &p  = samples.points[i];
            const double dx = std::abs(p[0] - scene.surface_load.center[0]);
            const double dy =
              dim == 3 ? std::abs(p[1] - scene.surface_load.center[1]) : 0.0;
            const auto key =
              std::make_pair(std::lround(std::min(dx, dy) * 1e9),
                             std::lround(std::max(dx, dy) * 1e9));
            const auto it = index.emplace(key, offsets.size()).first;
            if (it->second == offsets.size())
              offsets.emplace_back(std::max(dx, dy), std::min(dx, dy));
            of_point.push_back(it->second);
          }
        std::vector<double> exact(offsets.size());
#pragma omp parallel for schedule(dynamic)
        for (std::size_t j = 0; j < offsets.size(); ++j)
          {
            const double x = load.centre[0] + offsets[j].first;
            const double y = load.centre[1] + offsets[j].second;
            exact[j]       = dim == 3 ? lamb3->displacement_z(x, y, t)
                                      : lamb2->displacement_z(x, t);
          }
        SurfaceErrorRow row;
        row.method           = method;
        row.time             = t;
        row.n_points         = kept.size();
        row.exclusion_radius = exclusion;
        for (unsigned int m = 0; m < kept.size(); ++m)
          {
            const double e = exact[of_point[m]];
            row.err_inf =
              std::max(row.err_inf,
                       std::abs(samples.values[k * n + kept[m]] - e));
            row.sol_inf = std::max(row.sol_inf, std::abs(e));
          }
        row.relative = row.sol_inf > 0 ? row.err_inf / row.sol_inf : NAN;
        rows.push_back(row);
      }
    return rows;
  }

  void
  write_surface_error_csv(std::ostream                       &out,
                          const std::vector<SurfaceErrorRow> &rows)
  {
    out << "method,time,points,err_inf,sol_inf,rel_error\n"
        << std::setprecision(12);
    for (const auto &r : rows)
      out << r.method << "," << r.time << "," << r.n_points << "," << r.err_inf
          << "," << r.sol_inf << "," << r.relative << "\n";
  }

  template std::vector<SurfaceErrorRow>
  surface_errors(const Scene &, const SurfaceSamples<2> &, const std::string &);
  template std::vector<SurfaceErrorRow>
  surface_errors(const Scene &, const SurfaceSamples<3> &, const std::string &);
} // namespace elastosph
