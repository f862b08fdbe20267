#include <elastosph/base/exceptions.h>
#include <elastosph/base/stop_signal.h>

#include <cstring>
#include <sstream>

namespace elastosph
{
  namespace internal
  {
    volatile std::sig_atomic_t stop_signal   = 0;
    volatile std::sig_atomic_t stop_deferred = 0;
  } // namespace internal

  namespace
  {
    extern "C" void
    remember_stop_signal(const int signal)
    {
      // Not deferred yet, or a second Ctrl-C: stop now, the way the signal
      // would have. A repeated SIGTERM does not (the benchmark driver
      // repeats its own for the processes mpirun starts late).
      if (internal::stop_deferred == 0 ||
          (internal::stop_signal != 0 && signal == SIGINT))
        {
          std::signal(signal, SIG_DFL);
          std::raise(signal);
          return;
        }
      if (internal::stop_signal == 0)
        internal::stop_signal = signal;
    }
  } // namespace

  CaughtSignals::CaughtSignals(void (*handler)(int),
                               const std::initializer_list<int> signals,
                               const int                        flags)
  {
    struct sigaction catcher
    {};
    catcher.sa_handler = handler;
    catcher.sa_flags   = flags;
    sigemptyset(&catcher.sa_mask);
    for (const int s : signals)
      {
        struct sigaction before
        {};
        sigaction(s, nullptr, &before);
        if (before.sa_handler != SIG_IGN)
          {
            sigaction(s, &catcher, nullptr);
            previous.emplace_back(s, before);
          }
      }
  }

  void
  CaughtSignals::restore() const
  {
    for (const auto &p : previous)
      sigaction(p.first, &p.second, nullptr);
  }

  void
  catch_stop_signals()
  {
    // Reads and writes go on after the signal (the run stops at its next
    // step, not in the middle of a system call).
    CaughtSignals(remember_stop_signal, {SIGINT, SIGTERM, SIGHUP}, SA_RESTART);
  }

  void
  defer_stop_signals()
  {
    internal::stop_deferred = 1;
  }

  void
  throw_interrupted(const int           signal,
                    const std::string  &method,
                    const unsigned long step,
                    const double        time)
  {
    std::ostringstream what;
    what << "stopped by signal " << signal << " (" << strsignal(signal)
         << ") at " << method << " step " << step << ", t = " << time;
    throw InterruptedError(signal, what.str());
  }

  void
  stop_if_requested(const std::string  &method,
                    const unsigned long step,
                    const double        time)
  {
    if (const int s = stop_requested(); s != 0)
      throw_interrupted(s, method, step, time);
  }
} // namespace elastosph
