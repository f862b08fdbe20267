#ifndef elastosph_base_stop_signal_h
#define elastosph_base_stop_signal_h

#include <csignal>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace elastosph
{
  namespace internal
  {
    /// The signal that asked the run to stop, 0 while none did.
    extern volatile std::sig_atomic_t stop_signal;
    /// Whether a stop signal waits for the next step (defer_stop_signals()).
    extern volatile std::sig_atomic_t stop_deferred;
  } // namespace internal

  /**
   * @p handler installed for each of @p signals that is not ignored (one
   * that is, SIGHUP under nohup, stays ignored), with sigaction's @p flags;
   * restore() puts the earlier actions back.
   */
  class CaughtSignals
  {
  public:
    CaughtSignals(void (*handler)(int),
                  std::initializer_list<int> signals,
                  int                        flags);

    void
    restore() const;

  private:
    std::vector<std::pair<int, struct sigaction>> previous;
  };

  /**
   * Catch SIGINT, SIGTERM and SIGHUP (those not ignored). Until
   * defer_stop_signals() they end the program as they would have (the
   * set-up, which writes nothing, stops at once); after it they ask the run
   * to stop instead: the time loops throw InterruptedError at their next
   * step, so that the run removes what it wrote and puts back the earlier
   * results it was to replace, as a failed run does. A second SIGINT ends
   * the program at once, as a second Ctrl-C is expected to.
   */
  void
  catch_stop_signals();

  /**
   * From now on a caught stop signal waits for the next time step (see
   * catch_stop_signals(); without that, signals keep their own actions).
   */
  void
  defer_stop_signals();

  /// The signal that asked to stop (catch_stop_signals()), 0 while none did.
  inline int
  stop_requested()
  {
    return internal::stop_signal;
  }

  /**
   * Throws InterruptedError when a stop was requested; @p method, @p step and
   * @p time say where the run was.
   */
  void
  stop_if_requested(const std::string &method, unsigned long step, double time);

  /// Throws the InterruptedError for @p signal at that point of the run.
  [[noreturn]] void
  throw_interrupted(int                signal,
                    const std::string &method,
                    unsigned long      step,
                    double             time);
} // namespace elastosph

#endif
