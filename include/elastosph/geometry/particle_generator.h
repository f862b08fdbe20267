#ifndef elastosph_geometry_particle_generator_h
#define elastosph_geometry_particle_generator_h

#include <elastosph/sph/particle_set.h>

namespace elastosph
{
  template <int dim>
  class Domain;
  struct Scene;

  /**
   * The particles' spacing: the Particle spacing on a box; on a Gmsh mesh
   * the longest edge of the mesh refined until none is longer than it (up
   * to half of it).
   */
  template <int dim>
  double
  particle_spacing_on(const Scene &scene, const Domain<dim> &domain);

  /**
   * Generate the particles of @p domain at the scene's Particle spacing.
   *
   * - Box: exactly the lattice of spacing s whose outermost particles lie on
   *   the faces (s must divide every side; e.g. the paper's 7 / 0.5: 15^3).
   *   Lumped volumes are the trapezoidal weights; a particle on face f gets a
   *   patch (id f, outward unit normal times its trapezoidal share of f).
   *   Virtual particles: the lattice extended by N layers in every
   *   direction, minus the box (so edges and corners are filled too).
   * - Mesh: the vertices of the Gmsh mesh, refined globally until no cell
   *   edge is longer than s. Lumped volumes are cell volume / 2^dim summed
   *   over the cells at a vertex; patches are face area / 2^(dim-1) times
   *   the face normal summed over the boundary faces at a vertex, per id.
   *   Virtual particles: each boundary vertex moved outward along its
   *   normal by k s, k = 1..N.
   * - Geometry / Particle jitter > 0 (box only): every real particle off the
   *   boundary is moved by a uniform random amount in [-jitter, jitter] s
   *   per coordinate, deterministic for the Jitter seed; boundary and
   *   virtual particles and all lumped volumes stay as above.
   *
   * Throws InputError when the spacing does not fit the box.
   */
  template <int dim>
  ParticleSet<dim>
  generate_particles(const Scene &scene, const Domain<dim> &domain);
} // namespace elastosph

#endif
