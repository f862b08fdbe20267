#ifndef elastosph_base_exceptions_h
#define elastosph_base_exceptions_h

#include <stdexcept>
#include <string>

namespace elastosph
{
  /**
   * A user error in a scene: a bad entry, value or combination. The message
   * names the file, line, entry, the value given and what is allowed; the
   * program prints it and exits non-zero before writing any output.
   */
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * A run that went unstable (NaN or energy blow-up). The message says when
   * (step, time), where (particle, position) and the likely cause.
   */
  class InstabilityError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /**
   * A run asked to stop by a signal (Ctrl-C, kill, hang-up; see
   * catch_stop_signals()): it removes what it wrote, like a failed run, and
   * the program exits with 128 + the signal's number, as the shell reports
   * a process that signal ended.
   */
  class InterruptedError : public std::runtime_error
  {
  public:
    InterruptedError(const int signal, const std::string &what)
      : std::runtime_error(what)
      , signal(signal)
    {}

    /// The signal that asked to stop.
    int signal;
  };
} // namespace elastosph

#endif
