#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/grid/tria.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace elastosph
{
  template <int dim>
  Domain<dim>::Domain(const Scene &scene)
    : box(scene.geometry.shape == Shape::box)
    , mesh(std::make_unique<dealii::Triangulation<dim>>())
  {
    if (box)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            lower_corner[d] = scene.geometry.lower_corner[d];
            upper_corner[d] = scene.geometry.upper_corner[d];
          }
        dealii::GridGenerator::hyper_rectangle(*mesh,
                                               lower_corner,
                                               upper_corner,
                                               /*colorize=*/true);
      }
    else
      {
        dealii::GridIn<dim> grid_in(*mesh);
        std::ifstream       in(scene.mesh_path());
        try
          {
            grid_in.read_msh(in);
          }
        catch (const dealii::ExceptionBase &e)
          {
            std::ostringstream info;
            e.print_info(info);
            scene.fail("Geometry",
                       "Mesh file",
                       "cannot read '" + scene.mesh_path() +
                         "' as a Gmsh mesh of dimension " +
                         std::to_string(dim) + ": " + info.str());
          }
        // Both methods work on quadrilaterals / hexahedra only (tensor
        // product elements, lattice refinement); a simplex mesh would be
        // accepted here and fail later without a word.
        if (!mesh->all_reference_cells_are_hyper_cube())
          scene.fail(
            "Geometry",
            "Mesh file",
            "'" + scene.mesh_path() + "' has " +
              (dim == 2 ? "triangles" : "tetrahedra, prisms or pyramids") +
              "; allowed are " + (dim == 2 ? "quadrilaterals" : "hexahedra") +
              " only: recombine the mesh in Gmsh (Recombine "
              "Surface, or Mesh.RecombineAll = 1" +
              (dim == 3 ? " with Mesh.SubdivisionAlgorithm = 2" : "") + ").");
        const auto bbox = dealii::GridTools::compute_bounding_box(*mesh);
        lower_corner    = bbox.get_boundary_points().first;
        upper_corner    = bbox.get_boundary_points().second;
      }

    for (const auto &cell : mesh->active_cell_iterators())
      for (const auto &face : cell->face_iterators())
        if (face->at_boundary())
          areas[face->boundary_id()] += face->measure();
  }

  template <int dim>
  Domain<dim>::~Domain() = default;

  template <int dim>
  const dealii::Triangulation<dim, dim> &
  Domain<dim>::coarse_mesh() const
  {
    return *mesh;
  }

  template <int dim>
  std::vector<unsigned int>
  Domain<dim>::box_subdivisions(const Scene       &scene,
                                const double       size,
                                const std::string &section,
                                const std::string &entry) const
  {
    std::vector<unsigned int> n(dim);
    double                    points = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double length = upper_corner[d] - lower_corner[d];
        const double cells  = std::round(length / size);
        if (cells < 1 || std::fabs(cells * size - length) > 1e-9 * length)
          {
            // The value nearest the one given that divides every side (a
            // suggestion for this side alone would fail at the next one).
            double best = 0;
            for (double k = 1; k <= 4096; ++k)
              {
                const double candidate =
                  (upper_corner[0] - lower_corner[0]) / k;
                bool divides = true;
                for (unsigned int e = 0; e < dim; ++e)
                  {
                    const double side = upper_corner[e] - lower_corner[e];
                    divides =
                      divides &&
                      std::fabs(std::round(side / candidate) * candidate -
                                side) <= 1e-9 * side;
                  }
                if (divides && (best == 0 || std::fabs(candidate - size) <
                                               std::fabs(best - size)))
                  best = candidate;
              }
            scene.fail(
              section,
              entry,
              format_number(size) + " does not divide the box side " +
                format_number(length) + " along axis " + std::to_string(d) +
                "; allowed: " + format_number(length) + " / n for a whole n" +
                (best > 0
                   ? " that divides every side too, e.g. " +
                       format_number(best) + "."
                   : ", e.g. " + format_number(length / std::max(1.0, cells)) +
                       " (no common divisor of the sides "
                       "found)."));
          }
        n[d] = static_cast<unsigned int>(std::min(cells, 4e9));
        points *= cells + 1;
      }
    // Counted in double before anything is allocated: 32-bit counts would
    // wrap (4.3e9 particles read as 131073 before).
    if (points > 2e8)
      scene.fail(section,
                 entry,
                 format_number(size) + " gives " + format_number(points) +
                   " lattice points, more than the 2e8 allowed (tens of GB "
                   "of memory); use a larger value.");
    return n;
  }

  template <int dim>
  bool
  Domain<dim>::contains(const dealii::Point<dim> &p,
                        const double              tolerance) const
  {
    if (box)
      {
        for (unsigned int d = 0; d < dim; ++d)
          if (p[d] < lower_corner[d] - tolerance ||
              p[d] > upper_corner[d] + tolerance)
            return false;
        return true;
      }
    for (unsigned int d = 0; d < dim; ++d)
      if (p[d] < lower_corner[d] - tolerance ||
          p[d] > upper_corner[d] + tolerance)
        return false;
    // Straight-sided cells: the reference-cell test of each candidate cell.
    for (const auto &cell : mesh->active_cell_iterators())
      {
        auto bbox = cell->bounding_box();
        bbox.extend(tolerance);
        if (!bbox.point_inside(p))
          continue;
        try
          {
            const auto ref = dealii::StaticMappingQ1<dim>::mapping
                               .transform_real_to_unit_cell(cell, p);
            if (dealii::GeometryInfo<dim>::is_inside_unit_cell(
                  ref,
                  tolerance / cell->minimum_vertex_distance()))
              return true;
          }
        catch (const dealii::ExceptionBase &)
          {}
      }
    return false;
  }

  template <int dim>
  double
  Domain<dim>::volume_fraction(const dealii::Point<dim> &p,
                               const double              radius) const
  {
    // Gauss points in r (weight r^(dim-1)) times a direction rule whose
    // points avoid the coordinate planes, so that a flat face, edge or
    // corner through p gives exactly 1/2, 1/4, 1/8.
    static const dealii::QGauss<1> radial(8);
    static const dealii::QGauss<1> polar(16);
    const unsigned int             n_phi  = 32;
    double                         inside = 0, total = 0;
    const auto add = [&](const dealii::Point<dim> &q, const double weight) {
      total += weight;
      if (contains(q, 1e-12 * radius))
        inside += weight;
    };
    for (unsigned int i = 0; i < radial.size(); ++i)
      {
        const double r  = radius * radial.point(i)[0];
        const double wr = radial.weight(i) * std::pow(r, dim - 1);
        for (unsigned int j = 0; j < n_phi; ++j)
          {
            const double phi = 2 * M_PI * (j + 0.5) / n_phi;
            if (dim == 2)
              {
                dealii::Point<dim> q = p;
                q[0] += r * std::cos(phi);
                q[1] += r * std::sin(phi);
                add(q, wr);
              }
            else
              {
                for (unsigned int k = 0; k < polar.size(); ++k)
                  {
                    const double       c = 2 * polar.point(k)[0] - 1;
                    const double       s = std::sqrt(1 - c * c);
                    dealii::Point<dim> q = p;
                    q[0] += r * s * std::cos(phi);
                    q[1] += r * s * std::sin(phi);
                    q[dim - 1] += r * c;
                    add(q, wr * polar.weight(k));
                  }
              }
          }
      }
    return inside / total;
  }

  template <int dim>
  double
  Domain<dim>::area_fraction(const dealii::Point<dim>     &p,
                             const dealii::Tensor<1, dim> &normal,
                             const double                  radius) const
  {
    // Two unit tangents of the face plane.
    dealii::Tensor<1, dim> t1, t2;
    if (dim == 2)
      {
        t1[0] = -normal[1];
        t1[1] = normal[0];
      }
    else
      {
        dealii::Tensor<1, dim> a;
        a[std::fabs(normal[0]) < 0.9 ? 0 : 1] = 1;
        t1                                    = a - (a * normal) * normal;
        t1 /= t1.norm();
        t2 = dealii::cross_product_3d(normal, t1);
      }
    const double                   eps = 1e-6 * radius;
    static const dealii::QGauss<1> radial(8);
    const unsigned int             n_phi = dim == 2 ? 2 : 32;
    double                         on = 0, total = 0;
    for (unsigned int i = 0; i < radial.size(); ++i)
      {
        const double r  = radius * radial.point(i)[0];
        const double wr = radial.weight(i) * std::pow(r, dim - 2);
        for (unsigned int j = 0; j < n_phi; ++j)
          {
            const double             phi = 2 * M_PI * (j + 0.5) / n_phi;
            const dealii::Point<dim> q =
              dim == 2 ? p + r * (j == 0 ? 1. : -1.) * t1
                       : p + r * (std::cos(phi) * t1 + std::sin(phi) * t2);
            total += wr;
            if (contains(q - eps * normal, 1e-12 * radius) &&
                !contains(q + eps * normal, 1e-12 * radius))
              on += wr;
          }
      }
    return on / total;
  }

  template class Domain<2>;
  template class Domain<3>;
} // namespace elastosph
