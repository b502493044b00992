/// Stop requests (SIGINT, SIGTERM) and output schedules (model/run_control.h).

#include "model/run_control.h"

#include <atomic>
#include <cmath>
#include <csignal>

#include "model/errors.h"

namespace memdem::model {

namespace {

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag must be async-signal-safe");

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal.load(std::memory_order_relaxed) == sig) {  // second signal: give up at once
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal.store(sig, std::memory_order_relaxed);
}

}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    // A shell that ignores SIGINT for background jobs keeps it ignored (POSIX convention).
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    sigaction(sig, &sa, nullptr);
  }
}

int stop_signal() { return g_stop_signal.load(std::memory_order_relaxed); }

void request_stop(int signal) { g_stop_signal.store(signal, std::memory_order_relaxed); }

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

void check_stop(const std::string& where) {
  const int sig = stop_signal();
  if (sig != 0) throw Interrupted(sig, "interrupted by " + signal_name(sig) + " " + where);
}

void OutputSchedule::advance(double t, double slack) {
  if (!(interval_ > 0)) return;
  // k = the number of output times <= t + slack; the next one is (k + 1) interval.
  const double k = std::floor((t + slack) / interval_);
  next_ = (k + 1) * interval_;
  if (next_ <= t + slack) next_ = std::nextafter(t + slack, INFINITY);  // interval below ulp(t): next step
}

}  // namespace memdem::model
