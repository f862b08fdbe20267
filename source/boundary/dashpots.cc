#include <elastosph/boundary/dashpots.h>
#include <elastosph/scene/scene.h>
#include <elastosph/sph/sph_discretization.h>

namespace elastosph
{
  template <int dim>
  Dashpots<dim>::Dashpots(const Scene                  &scene,
                          const SPHDiscretization<dim> &disc)
  {
    const auto        &ps  = disc.particles();
    const auto        &x   = ps.position;
    const auto        &nb  = disc.neighbors();
    const unsigned int n   = disc.n_particles();
    const double       rho = scene.material.density;
    const double       cp  = scene.material.p_wave_speed();
    const double       cs  = scene.material.s_wave_speed();
    if (scene.boundary.transmitting_ids.empty())
      return;

    // rho C A_p of every transmitting patch, summed per particle, for the
    // particles on a transmitting face only (a tensor per particle of the
    // whole body would be written, and paged in, for a few faces).
    std::vector<unsigned int>           on_face;
    std::vector<dealii::Tensor<2, dim>> damping;
    for (unsigned int b = 0; b < n; ++b)
      {
        dealii::Tensor<2, dim> C;
        bool                   any = false;
        for (unsigned int p = ps.patch_start[b]; p < ps.patch_start[b + 1]; ++p)
          if (scene.boundary.kind(ps.patches[p].boundary_id) ==
              BoundaryKind::transmitting)
            {
              const auto nrm = disc.patch_normal(p);
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  C[i][j] +=
                    rho * disc.patch_area()[p] *
                    (cp * nrm[i] * nrm[j] + cs * ((i == j) - nrm[i] * nrm[j]));
              any = true;
            }
        if (any)
          {
            on_face.push_back(b);
            damping.push_back(C);
          }
      }
    if (scene.sph.traction_quadrature == TractionQuadrature::nodal)
      {
        // The nodal quadrature of the dashpot's virtual work, like the
        // loads: rho C A_p v_b / V_b at the patch's own particle, so the
        // dissipation is exactly the (negative) work in the V-weighted
        // energy.
        for (std::size_t k = 0; k < on_face.size(); ++k)
          row_list.push_back(
            Row{on_face[k], damping[k] / disc.volume()[on_face[k]]});
        return;
      }
    std::vector<int> slot(n, -1);
    for (std::size_t k = 0; k < on_face.size(); ++k)
      slot[on_face[k]] = int(k);
    for (unsigned int a = 0; a < n; ++a)
      {
        Row  row{a, {}};
        bool any = false;
        for (unsigned int k = nb.start[a]; k < nb.start[a + 1]; ++k)
          {
            const unsigned int b = nb.index[k];
            if (b < n && slot[b] >= 0)
              {
                row.D +=
                  disc.kernel().value(x[a].distance(x[b])) * damping[slot[b]];
                any = true;
              }
          }
        if (any)
          {
            row.D *= disc.alpha()[a];
            row_list.push_back(row);
          }
      }
  }

  template class Dashpots<2>;
  template class Dashpots<3>;
} // namespace elastosph
