#include <elastosph/base/text.h>
#include <elastosph/scene/input_check.h>

#include <deal.II/base/parameter_handler.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cctype>
#include <limits>
#include <regex>
#include <sstream>
#include <vector>

namespace elastosph
{
  namespace
  {
    namespace pt = boost::property_tree;

    // deal.II writes every character of a name but [a-zA-Z0-9] as _XX (hex).
    std::string
    demangle(const std::string &name)
    {
      std::string out;
      for (std::size_t i = 0; i < name.size(); ++i)
        if (name[i] == '_' && i + 2 < name.size() &&
            std::isxdigit(static_cast<unsigned char>(name[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(name[i + 2])))
          {
            out +=
              static_cast<char>(std::stoi(name.substr(i + 1, 2), nullptr, 16));
            i += 2;
          }
        else
          out += name[i];
      return out;
    }

    bool
    is_entry(const pt::ptree &node)
    {
      return node.count("value") > 0;
    }

    // Names of the entries (or subsections) declared in @p node.
    std::vector<std::string>
    names(const pt::ptree &node, const bool entries)
    {
      std::vector<std::string> out;
      for (const auto &child : node)
        if (is_entry(child.second) == entries)
          out.push_back(demangle(child.first));
      return out;
    }

    const pt::ptree *
    child(const pt::ptree &node, const std::string &name)
    {
      for (const auto &c : node)
        if (demangle(c.first) == name)
          return &c.second;
      return nullptr;
    }

    std::string
    lower(std::string s)
    {
      std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) {
        return std::tolower(c);
      });
      return s;
    }

    // Letters and digits only, in lower case: 'Particle  spacing' and
    // 'particle spacing' read the same.
    std::string
    squeezed(const std::string &s)
    {
      std::string out;
      for (const char c : s)
        if (std::isalnum(static_cast<unsigned char>(c)))
          out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return out;
    }

    std::size_t
    edit_distance(const std::string &a, const std::string &b)
    {
      std::vector<std::size_t> row(b.size() + 1);
      for (std::size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
      for (std::size_t i = 1; i <= a.size(); ++i)
        {
          std::size_t diagonal = row[0];
          row[0]               = i;
          for (std::size_t j = 1; j <= b.size(); ++j)
            {
              const std::size_t up = row[j];
              row[j]               = std::min({row[j] + 1,
                                               row[j - 1] + 1,
                                               diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
              diagonal             = up;
            }
        }
      return row[b.size()];
    }

    // The declared name closest to @p name, if it is close enough to be
    // the one meant (same letters, or a few typing errors).
    std::string
    closest(const std::string &name, const std::vector<std::string> &options)
    {
      std::string best;
      std::size_t best_distance = std::string::npos;
      for (const auto &o : options)
        {
          const std::size_t d = squeezed(o) == squeezed(name)
                                  ? 0
                                  : edit_distance(lower(o), lower(name));
          if (d < best_distance)
            {
              best_distance = d;
              best          = o;
            }
        }
      return best_distance <= std::max<std::size_t>(2, name.size() / 4) ? best
                                                                        : "";
    }

    std::string
    listed(const std::vector<std::string> &v)
    {
      std::string s;
      for (const auto &x : v)
        s += (s.empty() ? "" : ", ") + x;
      return s.empty() ? "none" : s;
    }

    // "no entry 'X' in subsection 'S'; did you mean 'Y'? Entries here: ..."
    // for an undeclared @p kind ("entry" or "subsection").
    std::string
    undeclared(const std::string              &kind,
               const std::string              &name,
               const std::string              &where,
               const std::vector<std::string> &options)
    {
      const std::string guess = closest(name, options);
      // A sweep file given as a scene.
      const std::string sweep =
        kind == "subsection" && lower(name) == "benchmark" &&
            where == "at the top level"
          ? " (a file with subsection 'Benchmark' is a sweep: run it with "
            "elastosph --benchmark)"
          : "";
      return "no " + kind + " '" + name + "' " + where + sweep +
             (guess.empty() ? "." : "; did you mean '" + guess + "'?") +
             (kind == "entry" ? " Entries" : " Subsections") +
             " here: " + listed(options) + ".";
    }

    std::string
    one_line(const std::string &text)
    {
      std::string msg;
      for (const char c : text)
        if (!std::isspace(static_cast<unsigned char>(c)))
          msg += c;
        else if (!msg.empty() && msg.back() != ' ')
          msg += ' ';
      while (!msg.empty() && msg.back() == ' ')
        msg.pop_back();
      return msg;
    }

    // deal.II's pattern descriptions in words.
    std::string
    in_words(const std::string &pattern)
    {
      std::smatch m;
      const auto  is = [&](const char *re) {
        return std::regex_match(pattern, m, std::regex(re));
      };
      std::string words;
      // positive_number()'s lower bound, the smallest normal double, as
      // deal.II writes it: the number must be > 0.
      const auto positive = [&m]() {
        std::ostringstream smallest;
        smallest << std::numeric_limits<double>::min();
        return m[1] == smallest.str();
      };
      if (is(R"(\[Double (\S+)\.\.\.(\S+) \(inclusive\)\])"))
        {
          const bool unbounded_above = m[2] == "MAX_DOUBLE";
          if (m[1] == "-MAX_DOUBLE")
            words =
              unbounded_above ? "a number" : "a number <= " + std::string(m[2]);
          else if (positive())
            words = unbounded_above
                      ? std::string("a number > 0")
                      : "a number in (0, " + std::string(m[2]) + "]";
          else
            words = unbounded_above ? "a number >= " + std::string(m[1])
                                    : "a number from " + std::string(m[1]) +
                                        " to " + std::string(m[2]);
        }
      else if (is(R"(\[Integer range (\S+)\.\.\.(\S+) \(inclusive\)\])"))
        words = m[1] == "-MAX_INT"
                  ? (m[2] == "MAX_INT" ? std::string("an integer")
                                       : "an integer <= " + std::string(m[2]))
                : m[2] == "MAX_INT" ? "an integer >= " + std::string(m[1])
                                    : "an integer from " + std::string(m[1]) +
                                        " to " + std::string(m[2]);
      else if (is(R"(\[Selection (.*) \])"))
        words = "one of " +
                std::regex_replace(std::string(m[1]), std::regex("\\|"), ", ");
      else if (is(R"(\[MultipleSelection (.*) \])"))
        words = "a comma list of " +
                std::regex_replace(std::string(m[1]), std::regex("\\|"), ", ");
      else if (is(R"(\[Bool\])"))
        words = "true or false";
      // The words alone (deal.II's form of a "> 0" bound, 2.22507e-308,
      // would confuse); deal.II's description where there are none.
      return words.empty() ? pattern : words;
    }
  } // namespace

  std::vector<PrmLine>
  prm_lines(const std::string &text)
  {
    std::vector<PrmLine> lines;
    std::istringstream   in(text);
    std::string          line;
    for (unsigned long number = 1; std::getline(in, line); ++number)
      {
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        std::string        keyword, rest;
        if (!(words >> keyword))
          continue;
        std::getline(words, rest);
        lines.push_back({number, lower(keyword), rest, line});
      }
    return lines;
  }

  std::string
  prm_name(const PrmLine &line)
  {
    const auto parts =
      split_list(line.rest.substr(0, line.rest.find('=')), '\n');
    return parts.empty() ? std::string() : parts.front();
  }

  std::string
  line_place(const std::string  &file_name,
             const std::string  &line_text,
             const unsigned long number,
             const unsigned long own_lines)
  {
    if (own_lines == 0 || number <= own_lines)
      return file_name + ":" + std::to_string(number);
    return "'" + one_line(line_text) + "' (added to " + file_name + ")";
  }

  std::string
  parse_error_message(const dealii::ParameterHandler &prm,
                      const std::string              &text,
                      const std::string              &file_name,
                      const std::string              &deal_message,
                      const unsigned long             own_lines)
  {
    const std::string fallback =
      "Error in " + file_name + ": " + one_line(deal_message);
    // Which of deal.II's refusals it is, by its own text; the line it names
    // must be one of this file's (not an included file's).
    const bool no_entry =
      deal_message.find("No entry with name") != std::string::npos;
    const bool no_subsection =
      deal_message.find("no such subsection") != std::string::npos;
    const bool bad_value =
      deal_message.find("does not match the given pattern") !=
      std::string::npos;
    std::smatch m;
    if (!(no_entry || no_subsection || bad_value) ||
        !std::regex_search(deal_message,
                           m,
                           std::regex(
                             "Line <([0-9]+)> of file <(.*?)>?:\\s")) ||
        (m[2] != file_name && std::string(m[2]) + ">" != file_name))
      return fallback;
    const unsigned long bad_line = std::stoul(m[1]);

    pt::ptree tree;
    try
      {
        std::stringstream json;
        prm.print_parameters(json, dealii::ParameterHandler::JSON);
        pt::read_json(json, tree);
      }
    catch (const std::exception &)
      {
        return fallback;
      }

    // Follow subsection/end (keywords in any case, as deal.II takes them)
    // up to the line deal.II refused.
    std::vector<const pt::ptree *> nodes = {&tree};
    std::vector<std::string>       path;
    for (const auto &l : prm_lines(text))
      {
        const unsigned long number  = l.number;
        const std::string  &keyword = l.keyword;
        const std::string  &line    = l.text;
        const std::string   place =
          line_place(file_name, line, number, own_lines) + ": ";
        const std::string where = path.empty()
                                    ? "at the top level"
                                    : "in subsection '" + path.back() + "'";
        const pt::ptree  *node  = nodes.back();
        if (keyword == "subsection")
          {
            const std::string name = prm_name(l);
            const pt::ptree  *next = node ? child(*node, name) : nullptr;
            if (number == bad_line && no_subsection && node &&
                (!next || is_entry(*next)))
              {
                return place + undeclared("subsection",
                                          name,
                                          where,
                                          names(*node, false));
              }
            nodes.push_back(next);
            path.push_back(name);
          }
        else if (keyword == "end")
          {
            if (nodes.size() > 1)
              {
                nodes.pop_back();
                path.pop_back();
              }
          }
        else if (keyword == "set" && number == bad_line && node)
          {
            const std::string name  = prm_name(l);
            const pt::ptree  *entry = child(*node, name);
            if (no_entry && (!entry || !is_entry(*entry)))
              {
                return place +
                       undeclared("entry", name, where, names(*node, true));
              }
            if (!bad_value || !entry || !is_entry(*entry))
              return fallback;
            // The value as deal.II read it (a continued line whole).
            std::smatch       v;
            const std::string value =
              std::regex_search(deal_message,
                                v,
                                std::regex(
                                  "The entry value\\s*\\n\\s*([^\\n]*)\\n"))
                ? one_line(v[1])
                : "";
            return place + "entry '" + name + "' " + where + ": '" + value +
                   "' is not allowed; allowed: " +
                   in_words(one_line(
                     entry->get<std::string>("pattern_description", "?"))) +
                   ".";
          }
        if (number >= bad_line)
          break;
      }
    return fallback;
  }
} // namespace elastosph
