#include <elastosph/sph/particle_set.h>

#include <set>

namespace elastosph
{
  template <int dim>
  dealii::Tensor<1, dim>
  ParticleSet<dim>::vector_area(const unsigned int a) const
  {
    dealii::Tensor<1, dim> s;
    for (unsigned int p = patch_start[a]; p < patch_start[a + 1]; ++p)
      s += patches[p].vector_area;
    return s;
  }

  template <int dim>
  dealii::Tensor<1, dim>
  ParticleSet<dim>::normal(const unsigned int a) const
  {
    const auto s = vector_area(a);
    return s.norm() > 0 ? s / s.norm() : s;
  }

  template <int dim>
  std::map<unsigned int, unsigned int>
  ParticleSet<dim>::count_per_boundary_id() const
  {
    std::map<unsigned int, unsigned int> counts;
    for (unsigned int a = 0; a + 1 < patch_start.size(); ++a)
      {
        // A particle on a fold has two patches of one id: it counts once.
        std::set<unsigned int> ids;
        for (unsigned int p = patch_start[a]; p < patch_start[a + 1]; ++p)
          ids.insert(patches[p].boundary_id);
        for (const unsigned int id : ids)
          ++counts[id];
      }
    return counts;
  }

  template <int dim>
  std::map<unsigned int, double>
  ParticleSet<dim>::area_per_boundary_id() const
  {
    std::map<unsigned int, double> areas;
    for (const auto &p : patches)
      areas[p.boundary_id] += p.vector_area.norm();
    return areas;
  }

  template class ParticleSet<2>;
  template class ParticleSet<3>;
} // namespace elastosph
