#pragma once
/// Run control shared by both solvers: stop requests from SIGINT / SIGTERM, and output schedules. Neither
/// touches the mechanics; both are polled once per step.

#include <string>

namespace memdem::model {

/// Installs handlers for SIGINT and SIGTERM that only record the signal (async-signal-safe); the solvers stop at
/// the next step boundary (check_stop). A second signal of the same kind ends the program at once (default
/// action), so a run that does not poll can still be stopped.
void install_stop_handlers();

/// The signal that requested a stop (SIGINT, SIGTERM), or 0. One relaxed atomic load: cheap enough per step.
int stop_signal();

/// Throws Interrupted ("interrupted by SIGINT " + where) if a stop was requested. Call where the state is
/// consistent (between steps); `where` names the time or level reached, e.g. "at t = 1.2 s, step 4000".
void check_stop(const std::string& where);
/// check_stop with the description built only when a stop is pending.
template <class Where>
void check_stop_lazy(Where&& where) {
  if (stop_signal() != 0) check_stop(where());
}

/// Sets or clears the stop request as a signal would (tests; 0 clears).
void request_stop(int signal);

/// "SIGINT", "SIGTERM" or "signal N".
std::string signal_name(int signal);

/// Output times k * interval for k = 1, 2, ... (the caller writes t = 0 itself). The next time is computed from
/// k, never by summing intervals: no drift over long runs, and no endless loop when the interval is far below
/// the step (one output per step at most, then).
class OutputSchedule {
 public:
  /// interval <= 0: never due.
  explicit OutputSchedule(double interval) : interval_(interval), next_(interval) {}
  /// True if an output time lies at or before t (within slack, e.g. 1e-9 of the step).
  bool due(double t, double slack) const { return interval_ > 0 && t >= next_ - slack; }
  /// Marks every output time up to t + slack as done.
  void advance(double t, double slack);
  double next() const { return next_; }
  double interval() const { return interval_; }

 private:
  double interval_;
  double next_;
};

}  // namespace memdem::model
