#include <elastosph/base/text.h>
#include <elastosph/io/particle_output.h>

#include <deal.II/base/data_out_base.h>

#include <fstream>

namespace elastosph
{
  template <int dim>
  void
  write_particle_vtu(const std::string                     &file_name,
                     const std::vector<dealii::Point<dim>> &points,
                     const std::vector<ParticleField>      &fields,
                     const double                           time)
  {
    using namespace dealii;
    unsigned int n_components = 0;
    for (const auto &f : fields)
      n_components += f.n_components;
    std::vector<DataOutBase::Patch<0, dim>> patches(points.size());
    for (unsigned int a = 0; a < points.size(); ++a)
      {
        patches[a].vertices[0] = points[a];
        patches[a].patch_index = a;
        patches[a].data.reinit(n_components, 1);
        unsigned int c = 0;
        for (const auto &f : fields)
          for (unsigned int k = 0; k < f.n_components; ++k)
            patches[a].data(c++, 0) = (*f.values)[a * f.n_components + k];
      }
    std::vector<std::string> names;
    std::vector<
      std::tuple<unsigned int,
                 unsigned int,
                 std::string,
                 DataComponentInterpretation::DataComponentInterpretation>>
                 ranges;
    unsigned int c = 0;
    for (const auto &f : fields)
      {
        for (unsigned int k = 0; k < f.n_components; ++k)
          names.push_back(
            f.n_components == 1 ? f.name : f.name + "_" + std::to_string(k));
        if (f.n_components == dim)
          ranges.emplace_back(
            c,
            c + dim - 1,
            f.name,
            DataComponentInterpretation::component_is_part_of_vector);
        c += f.n_components;
      }
    DataOutBase::VtkFlags flags(time);
    std::ofstream         out(file_name);
    DataOutBase::write_vtu(patches, names, ranges, flags, out);
    close_checked(out, file_name);
  }

  void
  write_pvd(const std::string                                 &file_name,
            const std::vector<std::pair<double, std::string>> &records)
  {
    std::ofstream out(file_name);
    dealii::DataOutBase::write_pvd_record(out, records);
    close_checked(out, file_name);
  }

  template void
  write_particle_vtu(const std::string &,
                     const std::vector<dealii::Point<2>> &,
                     const std::vector<ParticleField> &,
                     double);
  template void
  write_particle_vtu(const std::string &,
                     const std::vector<dealii::Point<3>> &,
                     const std::vector<ParticleField> &,
                     double);
} // namespace elastosph
