#include <elastosph/base/text.h>
#include <elastosph/io/surface_samples.h>

#include <fstream>
#include <iomanip>

namespace elastosph
{
  template <int dim>
  void
  SurfaceSamples<dim>::write_csv(const std::string &file_name) const
  {
    std::ofstream out(file_name);
    out << (dim == 3 ? "t,x,y,z,uz\n" : "t,x,y,uy\n") << std::setprecision(12);
    const std::size_t n = points.size();
    for (std::size_t k = 0; k < times.size(); ++k)
      for (std::size_t i = 0; i < n; ++i)
        {
          out << times[k];
          for (unsigned int d = 0; d < dim; ++d)
            out << "," << points[i][d];
          out << "," << values[k * n + i] << "\n";
        }
    close_checked(out, file_name);
  }

  template struct SurfaceSamples<2>;
  template struct SurfaceSamples<3>;
} // namespace elastosph
