#ifndef elastosph_sph_sph_discretization_h
#define elastosph_sph_sph_discretization_h

#include <elastosph/boundary/boundary_parameters.h>
#include <elastosph/sph/kernel.h>
#include <elastosph/sph/neighbor_list.h>
#include <elastosph/sph/particle_set.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_parameters.h>

#include <vector>

namespace elastosph
{
  template <int dim>
  class Domain;
  struct Scene;

  /**
   * The quadrature data of the very-weak form on a particle set: the
   * neighbour lists, particle volumes V_a, boundary patch areas A_a (as
   * vector areas n A), and the kernel correction alpha_a, computed once from
   * the scene's choices (method.md sections 4-5):
   *
   * - Volumes. Shepard (eq. 4): V_a = FV_a / sum_b W_ab, the sum over real
   *   and virtual particles (virtual particles exist only to complete this
   *   sum), FV_a the volume fraction of a's support inside the domain for
   *   particles on the boundary (eq. 24-25; 1 elsewhere, and 1 everywhere
   *   when Volume correction is off).
   * - Areas. Per boundary patch (particle b, face f): Shepard (eq. 20/27):
   *   A_bf = FA_bf / sum_{c on f} S W_bc, FA the fraction of the in-plane
   *   support on the face; geometric: the exact share of the face.
   * - Kernel correction (eq. 28-29): alpha_a = 1 / sum_b W_ab V_b over real
   *   particles, for particles on the boundary; 1 elsewhere.
   */
  template <int dim>
  class SPHDiscretization
  {
  public:
    /// The scene's SPH section sets the quadrature; for Scheme = summation
    /// by parts its boundary conditions and surface load say where its
    /// Summation by parts closure goes: on the free face that carries the
    /// surface load (on every free face when there is none); every other
    /// face gets the highest-order closure.
    SPHDiscretization(const Scene       &scene,
                      const Domain<dim> &domain,
                      ParticleSet<dim>   particles);

    const ParticleSet<dim> &
    particles() const
    {
      return particle_set;
    }
    const Kernel<dim> &
    kernel() const
    {
      return kernel_function;
    }
    /// Neighbours of every real particle among real and virtual ones.
    const NeighborList &
    neighbors() const
    {
      return neighbor_list;
    }
    unsigned int
    n_particles() const
    {
      return particle_set.n_real();
    }

    /// V_a used by every kernel sum.
    const std::vector<double> &
    volume() const
    {
      return volumes;
    }
    /// alpha_a of eq. (29) (1 where no correction applies).
    const std::vector<double> &
    alpha() const
    {
      return alphas;
    }
    /// Area of each patch of particles() as used by the boundary sums
    /// (same indexing as particles().patches).
    const std::vector<double> &
    patch_area() const
    {
      return patch_areas;
    }
    /// Unit outward normal of each patch.
    dealii::Tensor<1, dim>
    patch_normal(unsigned int p) const;

    /// Sum over a's patches of normal times area: the vector area n_a A_a.
    dealii::Tensor<1, dim>
    vector_area(unsigned int a) const;

    /// Is b a real particle with a patch on any boundary?
    bool
    on_boundary(unsigned int b) const
    {
      return particle_set.on_boundary(b);
    }

    const SPHParameters &
    parameters() const
    {
      return prm;
    }

    /// Scheme = summation by parts: the summation-by-parts first derivative
    /// (order 4 or 6, SPH/Summation by parts order) along each axis of the
    /// box lattice, whose norm gave volume() and patch_area(); empty
    /// for the other schemes.
    const std::vector<SBPDerivative> &
    lattice_derivatives() const
    {
      return sbp;
    }

  private:
    SPHParameters              prm;
    ParticleSet<dim>           particle_set;
    Kernel<dim>                kernel_function;
    NeighborList               neighbor_list;
    std::vector<double>        volumes;
    std::vector<double>        alphas;
    std::vector<double>        patch_areas;
    std::vector<SBPDerivative> sbp;
  };
} // namespace elastosph

#endif
