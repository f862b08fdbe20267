#ifndef elastosph_base_text_h
#define elastosph_base_text_h

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace dealii
{
  namespace Patterns
  {
    class Double;
  }
} // namespace dealii

namespace elastosph
{
  /// The pattern of a number > 0 (and <= @p upper): deal.II's bounds are
  /// inclusive, so its lower one is the smallest normal double, which the
  /// input messages read as "> 0".
  dealii::Patterns::Double
  positive_number();
  dealii::Patterns::Double
  positive_number(double upper);

  /// Split @p text at @p separator and trim white space from each piece;
  /// empty pieces are dropped.
  std::vector<std::string>
  split_list(const std::string &text, char separator);

  /// @p text for a POSIX shell: in single quotes, a quote in it closed,
  /// escaped and reopened ('it'\''s').
  std::string
  shell_quoted(const std::string &text);

  /// The named constants a scene's expressions may use (Traction /
  /// Expression, Fixed displacement): pi.
  const std::map<std::string, double> &
  expression_constants();

  /**
   * Parse a comma-separated list of numbers, e.g. "-3.5, -3.5, -7". Throws
   * InputError naming @p entry and @p text when a piece is not a number or
   * when @p expected_size is non-zero and the count differs.
   */
  std::vector<double>
  parse_numbers(const std::string &text,
                const std::string &entry,
                unsigned int       expected_size = 0);

  /// Format a number the way it reads best in a message (shortest exact).
  std::string
  format_number(double value);

  /// "(x, y, z)": the @p n coordinates at @p x, each by format_number().
  std::string
  format_point(const double *x, unsigned int n);

  /// A number as JSON writes it: inf and nan, which JSON lacks, are null.
  std::string
  json_number(double value);

  /// @p text as a JSON string: quoted, with quotes, backslashes and control
  /// characters escaped.
  std::string
  json_string(const std::string &text);

  /**
   * Close @p out, written to @p path, and throw std::runtime_error naming
   * the file if anything failed (a full disk, ...): a truncated file must
   * not pass for a result.
   */
  void
  close_checked(std::ofstream &out, const std::string &path);
} // namespace elastosph

#endif
