#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>
#include <elastosph/geometry/domain.h>
#include <elastosph/geometry/mesh_refinement.h>
#include <elastosph/geometry/particle_generator.h>
#include <elastosph/scene/scene.h>

#include <deal.II/grid/tria.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace elastosph
{
  namespace
  {
    template <int dim>
    ParticleSet<dim>
    box_lattice(const Scene &scene, const Domain<dim> &domain)
    {
      const double                  s = scene.sph.particle_spacing;
      std::array<unsigned int, dim> n;
      std::array<unsigned int, dim> stride;
      const auto                    cells =
        domain.box_subdivisions(scene, s, "SPH", "Particle spacing");
      for (unsigned int d = 0; d < dim; ++d)
        n[d] = cells[d];
      const unsigned int layers = scene.sph.virtual_layers;

      ParticleSet<dim> particles;
      particles.spacing   = s;
      unsigned int n_real = 1;
      for (unsigned int d = 0; d < dim; ++d)
        {
          stride[d] = n_real;
          n_real *= n[d] + 1;
        }
      particles.position.reserve(n_real);
      particles.lumped_volume.reserve(n_real);
      particles.patch_start.reserve(n_real + 1);
      particles.patch_start.push_back(0);

      // Real particles, x fastest.
      for (unsigned int index = 0; index < n_real; ++index)
        {
          std::array<unsigned int, dim> i;
          std::array<double, dim>       w;
          dealii::Point<dim>            x;
          double                        volume = 1;
          for (unsigned int d = 0; d < dim; ++d)
            {
              i[d] = (index / stride[d]) % (n[d] + 1);
              // The upper face is placed exactly on the corner coordinate.
              x[d] =
                i[d] == n[d] ? domain.upper()[d] : domain.lower()[d] + i[d] * s;
              w[d] = (i[d] == 0 || i[d] == n[d]) ? 0.5 * s : s;
              volume *= w[d];
            }
          particles.position.push_back(x);
          particles.lumped_volume.push_back(volume);
          for (unsigned int d = 0; d < dim; ++d)
            for (const unsigned int side : {0u, 1u})
              if (i[d] == (side == 0 ? 0 : n[d]))
                {
                  BoundaryPatch<dim> patch;
                  patch.boundary_id = 2 * d + side;
                  double area       = 1;
                  for (unsigned int e = 0; e < dim; ++e)
                    if (e != d)
                      area *= w[e];
                  patch.vector_area[d] = side == 0 ? -area : area;
                  particles.patches.push_back(patch);
                }
          particles.patch_start.push_back(particles.patches.size());
        }

      // Virtual particles: the extended lattice outside the box.
      if (layers > 0)
        {
          std::array<unsigned int, dim> m;
          unsigned int                  n_ext = 1;
          for (unsigned int d = 0; d < dim; ++d)
            {
              m[d] = n[d] + 1 + 2 * layers;
              n_ext *= m[d];
            }
          for (unsigned int index = 0; index < n_ext; ++index)
            {
              unsigned int       rest    = index;
              bool               outside = false;
              dealii::Point<dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  const int k =
                    static_cast<int>(rest % m[d]) - static_cast<int>(layers);
                  rest /= m[d];
                  outside = outside || k < 0 || k > static_cast<int>(n[d]);
                  x[d]    = domain.lower()[d] + k * s;
                }
              if (outside)
                particles.position.push_back(x);
            }
        }
      return particles;
    }

    template <int dim>
    dealii::Tensor<1, dim>
    face_vector_area(
      const typename dealii::Triangulation<dim>::active_cell_iterator &cell,
      const unsigned int                                               f)
    {
      const auto             face = cell->face(f);
      dealii::Tensor<1, dim> n;
      if (dim == 2)
        {
          const auto t = face->vertex(1) - face->vertex(0);
          n[0]         = t[1];
          n[1]         = -t[0];
        }
      else
        {
          // Lexicographic quad vertices 0,1,2,3: diagonals 0-3 and 1-2.
          const auto d1 = face->vertex(3) - face->vertex(0);
          const auto d2 = face->vertex(2) - face->vertex(1);
          n             = 0.5 * dealii::cross_product_3d(d2, d1);
        }
      if (n * (face->center() - cell->center()) < 0)
        n = -n;
      return n;
    }

    template <int dim>
    double
    longest_edge(const dealii::Triangulation<dim> &mesh)
    {
      double longest = 0;
      for (const auto &cell : mesh.active_cell_iterators())
        for (unsigned int l = 0; l < cell->n_lines(); ++l)
          longest = std::max(longest, cell->line(l)->diameter());
      return longest;
    }

    // The domain's mesh refined until no edge is longer than the Particle
    // spacing: its vertices are the particles.
    template <int dim>
    void
    refine_to_spacing(const Scene                &scene,
                      const Domain<dim>          &domain,
                      dealii::Triangulation<dim> &mesh)
    {
      const double s = scene.sph.particle_spacing;
      mesh.copy_triangulation(domain.coarse_mesh());
      const double coarse = longest_edge(mesh);
      const auto   refuse = [&](const double smallest) {
        scene.fail("SPH",
                   "Particle spacing",
                   format_number(s) +
                     " needs more than 2e7 cells on this mesh; the smallest "
                       "spacing it allows is " +
                     format_number(smallest) + ".");
      };
      const GlobalRefinement plan =
        plan_global_refinement(coarse, mesh.n_active_cells(), s, dim, 1e-9);
      if (plan.too_many_cells())
        refuse(plan.finest);
      // The prediction assumes straight cells: the loop checks the others.
      while (longest_edge(mesh) > s * (1 + 1e-9))
        {
          if (mesh.n_active_cells() * std::pow(2.0, dim) > max_refined_cells)
            refuse(longest_edge(mesh));
          mesh.refine_global(1);
        }
    }

    template <int dim>
    ParticleSet<dim>
    mesh_vertices(const Scene &scene, const Domain<dim> &domain)
    {
      dealii::Triangulation<dim> mesh;
      refine_to_spacing(scene, domain, mesh);

      const unsigned int n_vertices = mesh.n_vertices();
      std::vector<int>   index(n_vertices, -1);
      ParticleSet<dim>   particles;
      // The vertices' spacing is the refined mesh's, at most s (0.25 for s
      // = 0.3 on a unit-cell mesh): the load's patches, the virtual layers
      // and the wide stencils of the consistent scheme measure with it.
      particles.spacing    = longest_edge(mesh);
      const auto &vertices = mesh.get_vertices();
      for (const auto &cell : mesh.active_cell_iterators())
        for (const unsigned int v : cell->vertex_indices())
          if (index[cell->vertex_index(v)] < 0)
            {
              index[cell->vertex_index(v)] = particles.position.size();
              particles.position.push_back(vertices[cell->vertex_index(v)]);
            }
      const unsigned int n_real = particles.position.size();
      particles.lumped_volume.assign(n_real, 0.0);
      // Each particle's patches: one per boundary id and direction. Faces
      // of one id that meet at a fold (more than 45 degrees apart: the
      // L-shape's re-entrant corner) keep patches of their own, since a
      // traction, a dashpot's C(n) |A| and the patch area are not linear in
      // the vector area (merged, the fold's area was 1/sqrt(2) of the
      // faces'); a smoothly curved face stays one patch.
      std::vector<std::vector<BoundaryPatch<dim>>> patch(n_real);
      for (const auto &cell : mesh.active_cell_iterators())
        {
          for (const unsigned int v : cell->vertex_indices())
            particles.lumped_volume[index[cell->vertex_index(v)]] +=
              cell->measure() / cell->n_vertices();
          for (const unsigned int f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                const auto area = face_vector_area<dim>(cell, f);
                const auto face = cell->face(f);
                for (unsigned int v = 0; v < face->n_vertices(); ++v)
                  {
                    auto      &own = patch[index[face->vertex_index(v)]];
                    const auto same =
                      std::find_if(own.begin(), own.end(), [&](const auto &q) {
                        return q.boundary_id == face->boundary_id() &&
                               q.vector_area * area > std::sqrt(0.5) *
                                                        q.vector_area.norm() *
                                                        area.norm();
                      });
                    if (same != own.end())
                      same->vector_area += area / face->n_vertices();
                    else
                      own.push_back(
                        {face->boundary_id(), area / face->n_vertices()});
                  }
              }
        }
      particles.patch_start.push_back(0);
      for (unsigned int a = 0; a < n_real; ++a)
        {
          // By id, as the patches of a box's particles come.
          std::stable_sort(patch[a].begin(),
                           patch[a].end(),
                           [](const auto &p, const auto &q) {
                             return p.boundary_id < q.boundary_id;
                           });
          for (const auto &p : patch[a])
            particles.patches.push_back(p);
          particles.patch_start.push_back(particles.patches.size());
        }
      for (unsigned int a = 0; a < n_real; ++a)
        if (particles.on_boundary(a))
          {
            const auto n = particles.normal(a);
            for (unsigned int k = 1; k <= scene.sph.virtual_layers; ++k)
              particles.position.push_back(particles.position[a] +
                                           k * particles.spacing * n);
          }
      return particles;
    }

    /**
     * Move every real particle that is not on the boundary by a uniform
     * random amount in [-jitter, jitter] spacing per coordinate. Boundary
     * particles stay where they are: they carry the face patches (the
     * quadrature of the Gamma terms, tractions and dashpots), so moving
     * them would put the surface quadrature off the surface and could take
     * them out of the domain. Virtual particles stay on the lattice too
     * (they only complete the kernel sums outside the body). The lumped
     * volumes stay the lattice's, so the total volume is unchanged. The
     * numbers come straight from std::mt19937, whose sequence the standard
     * fixes (unlike the distributions), so a seed gives the same particles
     * with any standard library.
     */
    template <int dim>
    void
    jitter_particles(ParticleSet<dim>  &particles,
                     const double       jitter,
                     const unsigned int seed)
    {
      std::mt19937 rng(seed);
      const double amplitude = jitter * particles.spacing;
      for (unsigned int a = 0; a < particles.n_real(); ++a)
        if (!particles.on_boundary(a))
          for (unsigned int d = 0; d < dim; ++d)
            {
              const double unit = (rng() + 0.5) / 4294967296.0; // in (0, 1)
              particles.position[a][d] += amplitude * (2 * unit - 1);
            }
    }
  } // namespace

  template <int dim>
  double
  particle_spacing_on(const Scene &scene, const Domain<dim> &domain)
  {
    if (domain.is_box())
      return scene.sph.particle_spacing;
    dealii::Triangulation<dim> mesh;
    refine_to_spacing(scene, domain, mesh);
    return longest_edge(mesh);
  }

  template double
  particle_spacing_on(const Scene &, const Domain<2> &);
  template double
  particle_spacing_on(const Scene &, const Domain<3> &);

  template <int dim>
  ParticleSet<dim>
  generate_particles(const Scene &scene, const Domain<dim> &domain)
  {
    auto particles = domain.is_box() ? box_lattice(scene, domain)
                                     : mesh_vertices(scene, domain);
    if (scene.geometry.jitter > 0)
      jitter_particles(particles,
                       scene.geometry.jitter,
                       scene.geometry.jitter_seed);
    return particles;
  }

  template ParticleSet<2>
  generate_particles(const Scene &, const Domain<2> &);
  template ParticleSet<3>
  generate_particles(const Scene &, const Domain<3> &);
} // namespace elastosph
