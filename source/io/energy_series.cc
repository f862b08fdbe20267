#include <elastosph/base/text.h>
#include <elastosph/io/energy_series.h>

#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace elastosph
{
  void
  EnergySeries::write_csv(const std::string &path) const
  {
    std::ofstream out(path);
    if (!out)
      throw std::runtime_error("cannot write '" + path + "'");
    out << "step,t,kinetic,strain,load_work,absorbed,total\n";
    out << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (const auto &row : data)
      out << row.step << ',' << row.time << ',' << row.kinetic << ','
          << row.strain << ',' << row.load_work << ',' << row.absorbed << ','
          << row.total() << '\n';
    close_checked(out, path);
  }

  EnergySeries
  EnergySeries::read_csv(const std::string &path)
  {
    std::ifstream in(path);
    if (!in)
      throw std::runtime_error("cannot read '" + path + "'");
    std::string line;
    std::getline(in, line); // header
    EnergySeries series;
    while (std::getline(in, line))
      {
        if (line.empty())
          continue;
        std::vector<double> values;
        std::stringstream   row(line);
        for (std::string cell; std::getline(row, cell, ',');)
          values.push_back(std::stod(cell));
        if (values.size() != 7)
          throw std::runtime_error("'" + path + "': a row has " +
                                   std::to_string(values.size()) +
                                   " columns, expected 7");
        series.add({static_cast<unsigned long>(values[0]),
                    values[1],
                    values[2],
                    values[3],
                    values[4],
                    values[5]});
      }
    return series;
  }
} // namespace elastosph
