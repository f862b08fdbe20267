#include <elastosph/base/exceptions.h>
#include <elastosph/base/text.h>

#include <deal.II/base/patterns.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace elastosph
{
  dealii::Patterns::Double
  positive_number()
  {
    return dealii::Patterns::Double(std::numeric_limits<double>::min());
  }

  dealii::Patterns::Double
  positive_number(const double upper)
  {
    return dealii::Patterns::Double(std::numeric_limits<double>::min(), upper);
  }

  namespace
  {
    std::string
    trim(const std::string &s)
    {
      const auto begin = s.find_first_not_of(" \t\r\n");
      if (begin == std::string::npos)
        return "";
      const auto end = s.find_last_not_of(" \t\r\n");
      return s.substr(begin, end - begin + 1);
    }
  } // namespace

  std::vector<std::string>
  split_list(const std::string &text, const char separator)
  {
    std::vector<std::string> pieces;
    std::string              piece;
    std::istringstream       in(text);
    while (std::getline(in, piece, separator))
      {
        piece = trim(piece);
        if (!piece.empty())
          pieces.push_back(piece);
      }
    return pieces;
  }

  std::vector<double>
  parse_numbers(const std::string &text,
                const std::string &entry,
                const unsigned int expected_size)
  {
    std::vector<double> values;
    for (const auto &piece : split_list(text, ','))
      {
        char *end          = nullptr;
        errno              = 0;
        const double value = std::strtod(piece.c_str(), &end);
        if (end == piece.c_str() || *end != '\0' || errno == ERANGE)
          throw InputError("Entry '" + entry + "': '" + piece + "' in '" +
                           text + "' is not a number.");
        // strtod reads "nan" and "inf", which every range check passes.
        if (!std::isfinite(value))
          throw InputError("Entry '" + entry + "': '" + piece + "' in '" +
                           text + "' is not a finite number.");
        values.push_back(value);
      }
    if (expected_size != 0 && values.size() != expected_size)
      throw InputError("Entry '" + entry + "': '" + text + "' has " +
                       std::to_string(values.size()) +
                       " components, but the scene's dimension needs " +
                       std::to_string(expected_size) + ".");
    return values;
  }

  std::string
  format_number(const double value)
  {
    std::ostringstream out;
    out.precision(12);
    out << value;
    return out.str();
  }

  std::string
  format_point(const double *x, const unsigned int n)
  {
    std::string s = "(";
    for (unsigned int d = 0; d < n; ++d)
      s += (d ? ", " : "") + format_number(x[d]);
    return s + ")";
  }

  std::string
  json_number(const double value)
  {
    if (!std::isfinite(value))
      return "null";
    std::ostringstream s;
    s << std::setprecision(10) << value;
    return s.str();
  }

  std::string
  json_string(const std::string &text)
  {
    std::string s = "\"";
    for (const char c : text)
      if (c == '"' || c == '\\')
        s += std::string("\\") + c;
      else if (static_cast<unsigned char>(c) < 0x20)
        {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          s += buf;
        }
      else
        s += c;
    return s + "\"";
  }

  void
  close_checked(std::ofstream &out, const std::string &path)
  {
    out.close();
    if (!out)
      throw std::runtime_error("error while writing '" + path + "'");
  }

  std::string
  shell_quoted(const std::string &text)
  {
    std::string q = "'";
    for (const char c : text)
      q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }

  const std::map<std::string, double> &
  expression_constants()
  {
    static const std::map<std::string, double> constants = {{"pi", M_PI}};
    return constants;
  }
} // namespace elastosph
