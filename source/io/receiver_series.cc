#include <elastosph/base/text.h>
#include <elastosph/io/receiver_series.h>

#include <deal.II/base/hdf5.h>

#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace elastosph
{
  template <int dim>
  ReceiverSeries<dim>::ReceiverSeries(std::vector<dealii::Point<dim>> positions)
    : points(std::move(positions))
  {}

  template <int dim>
  void
  ReceiverSeries<dim>::add_sample(
    const double                               t,
    const std::vector<dealii::Tensor<1, dim>> &displacements,
    const std::vector<dealii::Tensor<1, dim>> &velocities)
  {
    if (displacements.size() != points.size() ||
        velocities.size() != points.size())
      throw std::invalid_argument(
        "ReceiverSeries::add_sample: one value per receiver expected");
    // Strictly: resample()'s interpolation divides by time differences.
    if (!sample_times.empty() && !(t > sample_times.back()))
      throw std::invalid_argument(
        "ReceiverSeries::add_sample: times must increase (t = " +
        format_number(t) + " after " + format_number(sample_times.back()) +
        ")");
    sample_times.push_back(t);
    u.insert(u.end(), displacements.begin(), displacements.end());
    v.insert(v.end(), velocities.begin(), velocities.end());
  }

  template <int dim>
  const dealii::Tensor<1, dim> &
  ReceiverSeries<dim>::displacement(const unsigned int r,
                                    const unsigned int k) const
  {
    return u.at(k * points.size() + r);
  }

  template <int dim>
  const dealii::Tensor<1, dim> &
  ReceiverSeries<dim>::velocity(const unsigned int r,
                                const unsigned int k) const
  {
    return v.at(k * points.size() + r);
  }

  template <int dim>
  std::vector<double>
  ReceiverSeries<dim>::displacement_trace(const unsigned int r,
                                          const unsigned int c) const
  {
    std::vector<double> trace(n_times());
    for (unsigned int k = 0; k < n_times(); ++k)
      trace[k] = displacement(r, k)[c];
    return trace;
  }

  template <int dim>
  std::vector<double>
  ReceiverSeries<dim>::velocity_trace(const unsigned int r,
                                      const unsigned int c) const
  {
    std::vector<double> trace(n_times());
    for (unsigned int k = 0; k < n_times(); ++k)
      trace[k] = velocity(r, k)[c];
    return trace;
  }

  template <int dim>
  void
  ReceiverSeries<dim>::write_csv(const std::string &path) const
  {
    std::ofstream out(path);
    if (!out)
      throw std::runtime_error("cannot write '" + path + "'");
    static const char *axes = "xyz";
    out << "receiver";
    for (unsigned int d = 0; d < dim; ++d)
      out << ',' << axes[d];
    out << ",t";
    for (unsigned int d = 0; d < dim; ++d)
      out << ",u" << axes[d];
    for (unsigned int d = 0; d < dim; ++d)
      out << ",v" << axes[d];
    out << '\n';
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (unsigned int r = 0; r < n_receivers(); ++r)
      for (unsigned int k = 0; k < n_times(); ++k)
        {
          out << r;
          for (unsigned int d = 0; d < dim; ++d)
            out << ',' << points[r][d];
          out << ',' << sample_times[k];
          for (unsigned int d = 0; d < dim; ++d)
            out << ',' << displacement(r, k)[d];
          for (unsigned int d = 0; d < dim; ++d)
            out << ',' << velocity(r, k)[d];
          out << '\n';
        }
    close_checked(out, path);
  }

  namespace
  {
    // [receiver][time][component] flattened, as HDF5 stores it.
    template <int dim>
    std::vector<double>
    flatten(const ReceiverSeries<dim> &series, const bool velocity)
    {
      std::vector<double> data;
      data.reserve(series.n_receivers() * series.n_times() * dim);
      for (unsigned int r = 0; r < series.n_receivers(); ++r)
        for (unsigned int k = 0; k < series.n_times(); ++k)
          for (unsigned int d = 0; d < dim; ++d)
            data.push_back(velocity ? series.velocity(r, k)[d]
                                    : series.displacement(r, k)[d]);
      return data;
    }

    void
    write_array(const dealii::HDF5::Group  &group,
                const std::string          &name,
                const std::vector<hsize_t> &dimensions,
                const std::vector<double>  &data)
    {
      // HDF5 refuses empty datasets through the wrappers: skip them.
      if (data.empty())
        return;
      auto dataset = group.create_dataset<double>(name, dimensions);
      dataset.write(data);
    }
  } // namespace

  template <int dim>
  void
  ReceiverSeries<dim>::write_hdf5(const std::string    &path,
                                  const ReceiverSeries *raw) const
  {
    if (raw &&
        (raw->n_receivers() != n_receivers() || raw->n_times() != n_times()))
      throw std::invalid_argument(
        "ReceiverSeries::write_hdf5: the raw series has other receivers or "
        "times");
    dealii::HDF5::File file(path, dealii::HDF5::File::FileAccessMode::create);
    file.set_attribute("dimension", dim);
    // HDF5's wrappers write no empty dataset: without receivers the file
    // holds time only, and this count says why.
    file.set_attribute("receivers", n_receivers());
    file.set_attribute("layout",
                       std::string("displacement, velocity: [receiver][time]"
                                   "[component]; positions: [receiver][axis]"));
    std::vector<double> xyz;
    for (const auto &p : points)
      for (unsigned int d = 0; d < dim; ++d)
        xyz.push_back(p[d]);
    const hsize_t n_r = n_receivers(), n_t = n_times();
    write_array(file, "positions", {n_r, hsize_t(dim)}, xyz);
    write_array(file, "time", {n_t}, sample_times);
    write_array(file,
                "displacement",
                {n_r, n_t, hsize_t(dim)},
                flatten(*this, false));
    write_array(file,
                "velocity",
                {n_r, n_t, hsize_t(dim)},
                flatten(*this, true));
    if (raw)
      {
        auto group = file.create_group("raw");
        write_array(group,
                    "displacement",
                    {n_r, n_t, hsize_t(dim)},
                    flatten(*raw, false));
        write_array(group,
                    "velocity",
                    {n_r, n_t, hsize_t(dim)},
                    flatten(*raw, true));
      }
  }

  template <int dim>
  ReceiverSeries<dim>
  ReceiverSeries<dim>::read_csv(const std::string &path)
  {
    std::ifstream in(path);
    if (!in)
      throw std::runtime_error("cannot read '" + path + "'");
    std::string line;
    std::getline(in, line); // header
    const unsigned int n_columns = 2 + 3 * dim;
    // Rows come receiver by receiver; collect per receiver first.
    std::vector<dealii::Point<dim>>                  positions;
    std::vector<std::vector<double>>                 times;
    std::vector<std::vector<dealii::Tensor<1, dim>>> us, vs;
    while (std::getline(in, line))
      {
        if (line.empty())
          continue;
        std::vector<double> values;
        std::stringstream   row(line);
        std::string         cell;
        while (std::getline(row, cell, ','))
          values.push_back(std::stod(cell));
        if (values.size() != n_columns)
          throw std::runtime_error(
            "'" + path + "': a row has " + std::to_string(values.size()) +
            " columns, expected " + std::to_string(n_columns));
        const auto r = static_cast<unsigned int>(values[0]);
        if (r >= positions.size())
          {
            positions.resize(r + 1);
            times.resize(r + 1);
            us.resize(r + 1);
            vs.resize(r + 1);
          }
        // Each receiver's position from its own first row (rows of a later
        // receiver may come first).
        if (times[r].empty())
          for (unsigned int d = 0; d < dim; ++d)
            positions[r][d] = values[1 + d];
        times[r].push_back(values[1 + dim]);
        dealii::Tensor<1, dim> uu, vv;
        for (unsigned int d = 0; d < dim; ++d)
          {
            uu[d] = values[2 + dim + d];
            vv[d] = values[2 + 2 * dim + d];
          }
        us[r].push_back(uu);
        vs[r].push_back(vv);
      }
    ReceiverSeries series(positions);
    if (positions.empty())
      return series;
    for (unsigned int r = 0; r < positions.size(); ++r)
      if (times[r].size() != times[0].size())
        throw std::runtime_error(
          "'" + path +
          "': receivers have different numbers of "
          "samples (receiver " +
          std::to_string(r) + ": " + std::to_string(times[r].size()) +
          ", receiver 0: " + std::to_string(times[0].size()) + ")");
    for (unsigned int k = 0; k < times[0].size(); ++k)
      {
        std::vector<dealii::Tensor<1, dim>> uu(positions.size()),
          vv(positions.size());
        for (unsigned int r = 0; r < positions.size(); ++r)
          {
            if (times[r].size() != times[0].size())
              throw std::runtime_error("'" + path +
                                       "': receivers have different numbers "
                                       "of samples");
            if (times[r][k] != times[0][k])
              throw std::runtime_error(
                "'" + path + "': receiver " + std::to_string(r) +
                " has sample " + std::to_string(k) +
                " at t = " + format_number(times[r][k]) +
                ", receiver 0 at t = " + format_number(times[0][k]) +
                " (the series share one time "
                "grid)");
            uu[r] = us[r][k];
            vv[r] = vs[r][k];
          }
        series.add_sample(times[0][k], uu, vv);
      }
    return series;
  }

  template class ReceiverSeries<2>;
  template class ReceiverSeries<3>;
} // namespace elastosph
