#include <elastosph/geometry/domain.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sbp_derivative.h>
#include <elastosph/sph/sph_discretization.h>
#include <elastosph/sph/summation_by_parts_operator.h>

namespace elastosph
{
  template <int dim>
  SPHDiscretization<dim>::SPHDiscretization(const Scene       &scene,
                                            const Domain<dim> &domain,
                                            ParticleSet<dim>   particles)
    : prm(scene.sph)
    , particle_set(std::move(particles))
    , kernel_function(scene.sph.kernel, scene.sph.h())
  {
    const BoundaryParameters &boundary = scene.boundary;
    const auto               &x        = particle_set.position;
    const unsigned int        n        = particle_set.n_real();
    const double              R        = kernel_function.support_radius();
    // The summation-by-parts scheme needs no kernel sums unless the filter
    // or the deconvolution asks for them: no neighbour lists then (empty
    // rows), and its volumes and face weights come from the SBP norm.
    const bool kernel_sums =
      prm.scheme != Scheme::summation_by_parts || prm.smooths();
    if (kernel_sums)
      neighbor_list.build(x, n, R);
    else
      neighbor_list.start.assign(n + 1, 0);
    const auto &start = neighbor_list.start;
    const auto &index = neighbor_list.index;

    // Shepard volumes over real and virtual neighbours (eq. 4, 25); the
    // consistent scheme and the weak form use the exact (trapezoidal)
    // lumped volumes.
    volumes.resize(n);
    if (prm.scheme != Scheme::paper)
      volumes = particle_set.lumped_volume;
    else
#pragma omp parallel for schedule(static)
      for (unsigned int a = 0; a < n; ++a)
        {
          double sum = 0;
          for (unsigned int k = start[a]; k < start[a + 1]; ++k)
            sum += kernel_function.value(x[a].distance(x[index[k]]));
          const double fv =
            (prm.volume_correction && particle_set.on_boundary(a))
              ? domain.volume_fraction(x[a], R)
              : 1.0;
          volumes[a] = fv / sum;
        }

    // Patch areas: Shepard (eq. 20, 27) or geometric; without kernel sums
    // (summation by parts) they come from its norm below.
    patch_areas.resize(particle_set.patches.size());
    const double S = kernel_function.surface_constant();
#pragma omp parallel for schedule(dynamic, 64)
    for (unsigned int b = 0; b < (kernel_sums ? n : 0); ++b)
      for (unsigned int p = particle_set.patch_start[b];
           p < particle_set.patch_start[b + 1];
           ++p)
        {
          const auto &patch = particle_set.patches[p];
          if (prm.area_rule == AreaRule::geometric)
            {
              patch_areas[p] = patch.vector_area.norm();
              continue;
            }
          double sum = 0;
          for (unsigned int k = start[b]; k < start[b + 1]; ++k)
            {
              const unsigned int c = index[k];
              if (c >= n)
                continue;
              for (unsigned int q = particle_set.patch_start[c];
                   q < particle_set.patch_start[c + 1];
                   ++q)
                // Once per neighbour, also where its face of that id folds
                // (two patches).
                if (particle_set.patches[q].boundary_id == patch.boundary_id)
                  {
                    sum += S * kernel_function.value(x[b].distance(x[c]));
                    break;
                  }
            }
          const double fa = prm.area_correction
                              ? domain.area_fraction(x[b], patch_normal(p), R)
                              : 1.0;
          patch_areas[p]  = fa / sum;
        }

    // Summation by parts: volumes and face weights from the SBP norm,
    // H_a = prod_d h(i_d) and A_p = prod_{e != d} h(i_e) on a face normal
    // to axis d (the quadrature that makes the scheme symmetric and exact).
    if (prm.scheme == Scheme::summation_by_parts)
      {
        const auto cells =
          SummationByPartsOperator<dim>::lattice_shape(particle_set,
                                                       prm.sbp_order);
        std::array<unsigned int, dim> stride;
        unsigned int                  st = 1;
        for (unsigned int d = 0; d < dim; ++d)
          {
            // The box's faces are colorized: id 2 d at the lower end of
            // axis d, 2 d + 1 at the upper end. The optimised closure is
            // tuned for the surface wave along the loaded face (Surface
            // load/Boundary id, -1: none; also with Amplitude 0, as the
            // analyser's load-free boxes keep it); on the other free faces
            // it is one order less accurate across them, and at coarse
            // spacings its rows reach far in (2D box with free sides,
            // spacing 0.5, v_y over [0, 2] at (2, 0) / (3, 0): 0.64 / 5.5
            // with it on every free face, 0.27 / 2.3 on the loaded one only;
            // at 0.25 (3, 0) 0.40 -> 0.23).
            const int                 loaded = scene.surface_load.boundary_id;
            std::array<SBPClosure, 2> ends;
            for (const unsigned int e : {0u, 1u})
              {
                const int id = 2 * d + e;
                ends[e]      = boundary.kind(id) == BoundaryKind::free &&
                              (loaded < 0 || loaded == id)
                                 ? prm.sbp_closure
                                 : SBPClosure::highest_order;
              }
            sbp.emplace_back(cells[d],
                             particle_set.spacing,
                             prm.sbp_order,
                             ends);
            stride[d] = st;
            st *= cells[d] + 1;
          }
        for (unsigned int a = 0; a < n; ++a)
          {
            std::array<unsigned int, dim> i;
            volumes[a] = 1;
            for (unsigned int d = 0; d < dim; ++d)
              {
                i[d] = (a / stride[d]) % (cells[d] + 1);
                volumes[a] *= sbp[d].weight(i[d]);
              }
            for (unsigned int p = particle_set.patch_start[a];
                 p < particle_set.patch_start[a + 1];
                 ++p)
              {
                const auto nrm  = patch_normal(p);
                double     area = 1;
                for (unsigned int e = 0; e < dim; ++e)
                  if (std::abs(nrm[e]) < 0.5)
                    area *= sbp[e].weight(i[e]);
                patch_areas[p] = area;
              }
          }
      }

    // Kernel correction of boundary particles (eq. 28-29).
    alphas.assign(n, 1.0);
    if (prm.kernel_correction && kernel_sums)
#pragma omp parallel for schedule(static)
      for (unsigned int a = 0; a < n; ++a)
        if (particle_set.on_boundary(a))
          {
            double sum = 0;
            for (unsigned int k = start[a]; k < start[a + 1]; ++k)
              if (index[k] < n)
                sum += kernel_function.value(x[a].distance(x[index[k]])) *
                       volumes[index[k]];
            alphas[a] = 1.0 / sum;
          }
  }

  template <int dim>
  dealii::Tensor<1, dim>
  SPHDiscretization<dim>::patch_normal(const unsigned int p) const
  {
    const auto &s = particle_set.patches[p].vector_area;
    return s / s.norm();
  }

  template <int dim>
  dealii::Tensor<1, dim>
  SPHDiscretization<dim>::vector_area(const unsigned int a) const
  {
    dealii::Tensor<1, dim> s;
    for (unsigned int p = particle_set.patch_start[a];
         p < particle_set.patch_start[a + 1];
         ++p)
      s += patch_areas[p] * patch_normal(p);
    return s;
  }

  template class SPHDiscretization<2>;
  template class SPHDiscretization<3>;
} // namespace elastosph
