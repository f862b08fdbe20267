#ifndef elastosph_geometry_domain_h
#define elastosph_geometry_domain_h

#include <deal.II/base/point.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dealii
{
  template <int dim, int spacedim>
  class Triangulation;
}

namespace elastosph
{
  struct Scene;

  /**
   * The solid's domain, on a deal.II coarse mesh: a box (one colourised
   * cell: ids 0/1 at x = lower/upper, 2/3 in y, 4/5 in z) or a Gmsh mesh
   * (physical tags become boundary ids). It answers the geometric questions
   * of the particle and FEM set-up: inside tests and support fractions.
   */
  template <int dim>
  class Domain
  {
  public:
    /// Build the coarse mesh of @p scene; throws InputError on a bad mesh.
    explicit Domain(const Scene &scene);
    ~Domain();

    bool
    is_box() const
    {
      return box;
    }
    const dealii::Point<dim> &
    lower() const
    {
      return lower_corner;
    }
    const dealii::Point<dim> &
    upper() const
    {
      return upper_corner;
    }
    /// Distance below which a point counts as on the domain or a face:
    /// 1e-9 of the bounding box's diagonal (scene checks and both methods).
    double
    tolerance() const
    {
      return 1e-9 * (upper_corner - lower_corner).norm();
    }

    /// The coarse mesh (box: one cell).
    const dealii::Triangulation<dim, dim> &
    coarse_mesh() const;

    /// Boundary ids present on the mesh, with the area of each.
    const std::map<unsigned int, double> &
    boundary_areas() const
    {
      return areas;
    }

    /**
     * Cells per axis of a box lattice of edge @p size (particles or FE
     * cells). Throws the scene's InputError for @p entry of @p section when
     * @p size does not divide every side.
     */
    std::vector<unsigned int>
    box_subdivisions(const Scene       &scene,
                     double             size,
                     const std::string &section,
                     const std::string &entry) const;

    /// Is @p p in the closed domain (within @p tolerance)?
    bool
    contains(const dealii::Point<dim> &p, double tolerance = 1e-10) const;

    /**
     * Fraction of the ball of @p radius around @p p that lies in the domain
     * (eq. 24), by a product quadrature in polar coordinates.
     */
    double
    volume_fraction(const dealii::Point<dim> &p, double radius) const;

    /**
     * Fraction of the disc (3D; a segment in 2D) of @p radius around the
     * boundary point @p p, in the plane through @p p normal to the outward
     * face normal @p normal, that lies on the boundary (eq. 26). A point q
     * of the disc counts when q - eps n is inside and q + eps n outside.
     */
    double
    area_fraction(const dealii::Point<dim>     &p,
                  const dealii::Tensor<1, dim> &normal,
                  double                        radius) const;

  private:
    bool                                             box = true;
    dealii::Point<dim>                               lower_corner;
    dealii::Point<dim>                               upper_corner;
    std::unique_ptr<dealii::Triangulation<dim, dim>> mesh;
    std::map<unsigned int, double>                   areas;
  };
} // namespace elastosph

#endif
