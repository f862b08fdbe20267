#ifndef elastosph_scene_input_check_h
#define elastosph_scene_input_check_h

#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace elastosph
{
  /// A line of a parameter file as the ParameterHandler reads it.
  struct PrmLine
  {
    /// From 1.
    unsigned long number;
    /// The first word in lower case (deal.II takes keywords in any case):
    /// "subsection", "set", "end", ...
    std::string keyword;
    /// What follows the keyword, without the comment.
    std::string rest;
    /// The line without the comment.
    std::string text;
  };

  /// The lines of @p text that hold a keyword, in order: the one reading
  /// of the file's structure behind SceneSource and parse_error_message().
  std::vector<PrmLine>
  prm_lines(const std::string &text);

  /// The name of a "subsection" line's or a "set" line's target: the rest
  /// up to '=' (set), trimmed.
  std::string
  prm_name(const PrmLine &line);

  /**
   * The message for a parameter file that deal.II's ParameterHandler
   * refused to parse, in the project's form "file:line: ...": an entry or
   * subsection that is not declared is named with its subsection, the names
   * that are declared there, and the closest one ("did you mean ...?"); a
   * value that does not match its pattern is named with its entry and
   * subsection and what the pattern allows. @p prm holds the declarations,
   * @p text the file's content, @p deal_message deal.II's own message,
   * which is returned (on one line) when neither case applies.
   */
  std::string
  parse_error_message(const dealii::ParameterHandler &prm,
                      const std::string              &text,
                      const std::string              &file_name,
                      const std::string              &deal_message,
                      unsigned long                   own_lines = 0);

  /**
   * Where line @p number (from 1) of a text is: "file:number" for the
   * file's own lines, "'the line' (added to file)" for lines appended to it
   * (those after the first @p own_lines; 0: all lines are the file's), as
   * the benchmark driver appends a configuration's overrides to its base
   * scene.
   */
  std::string
  line_place(const std::string &file_name,
             const std::string &line_text,
             unsigned long      number,
             unsigned long      own_lines);
} // namespace elastosph

#endif
