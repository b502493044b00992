#pragma once
/// The FEM reference's step rules (doc/theory.md F6, F7): the breakpoints of the load history, the dynamic
/// step controller (Zienkiewicz-Xie local error estimate of Newmark / HHT on a dyadic ladder below a cap,
/// steps landing on every breakpoint, Newton cuts kept and grown back gradually, a floor), the same memory for
/// the static increments (load, arc length, displacement), and the output schedule. Pure logic: no deal.II,
/// no I/O; the analyses in analysis.cpp drive it.

#include <string>
#include <vector>

#include "model/model.h"

namespace memdem::fem_ref {

/// Times in (0, duration] at which the external load may change slope or jump (F6): the kinks and jumps of
/// every time function a load uses, the start and end of every ground-motion record, and each record's samples
/// time_shift + k dt.
struct LoadBreakpoints {
  std::vector<double> times;  ///< function kinks and jumps, record starts and ends, the duration [s]; sorted, unique
  double sample_dt = 0;       ///< first ground-motion component: sample interval [s]; 0: no record
  double sample_end = 0;      ///< its last sample time in use [s]
  double sample_start = 0;    ///< its first sample time (the time shift) [s]
  struct Samples {
    double start = 0, dt = 0, end = 0;
  };
  std::vector<Samples> more_samples;  ///< the other components' sample grids
  /// The smallest sample interval of any record [s]; 0: no record.
  double min_sample_dt() const;
  /// The first breakpoint later than t + tol (the duration at the latest).
  double next_after(double t, double tol) const;
};

/// Breakpoints of the model's dynamic load (functions referenced by loads, ground motion) up to the duration.
LoadBreakpoints load_breakpoints(const model::Model& m);

/// Largest |value| a time function takes [-] (piecewise linear: at its breakpoints).
double function_peak(const model::TimeFunction& f);

/// Newton iterations up to which a converged step counts as easy (may grow, F7): all but the last allowed one
/// (a step converging only in its last iteration is at the edge of failing). Growing after any other success
/// keeps the average step close to what converges; a premature growth costs one failed attempt and makes the
/// next growth wait longer (StepMemory).
inline int easy_iterations(int max_iterations) { return max_iterations > 1 ? max_iterations - 1 : 1; }

/// The settings of the dynamic step rule (F6).
struct StepRule {
  bool adaptive = true;     ///< error-controlled ("auto"); false: the fixed step h_cap (cut only on Newton failure)
  double h_cap = 0;         ///< largest step [s]
  double tolerance = 1e-3;  ///< adaptive: accumulated relative error over the run (the rho of StepController)
  double duration = 0;      ///< [s]
  int easy_iterations = 29; ///< a step converging within this many Newton iterations is "easy" (may grow)
};

/// Step-size memory shared by the dynamic and static loops (F7): a cut halves the step and keeps it; the step
/// doubles back after `grow_after` consecutive easy successes, never above the nominal step. A failure within
/// `grow_after` successes of a growth doubles `grow_after` (up to 64: a step that fails again when grown is
/// retried ever more cautiously), a later failure resets it to kGrowAfter. Below the floor (nominal /
/// 2^kFloorHalvings) the caller stops with a message.
class StepMemory {
 public:
  /// Halvings from the nominal step to the floor (the old code gave up after 10 to 20 cuts in a row).
  static constexpr int kFloorHalvings = 12;
  /// Consecutive easy successes before the first doubling.
  static constexpr int kGrowAfter = 3;
  static constexpr int kGrowAfterMax = 64;

  /// The floor is nominal / 2^floor_halvings.
  explicit StepMemory(double nominal, int floor_halvings = kFloorHalvings);
  int floor_halvings() const { return floor_halvings_; }
  double step() const { return h_; }
  double nominal() const { return nominal_; }
  double floor() const { return floor_; }
  /// Halves the step (and makes later growth more cautious). Returns false if the new step is below the floor.
  bool fail();
  /// A success at the current step; `may_grow`: the caller judges the step easy (and accurate enough).
  void succeed(bool may_grow);
  /// Halves the step without counting a failure (an error-controlled reduction). False below the floor.
  bool shrink();
  long failures() const { return failures_; }
  /// Consecutive failures since the last success.
  int failures_in_a_row() const { return in_a_row_; }

 private:
  double nominal_, h_, floor_;
  int floor_halvings_;
  int streak_ = 0, grow_after_ = kGrowAfter, in_a_row_ = 0, since_growth_ = kGrowAfterMax;
  long failures_ = 0;
};

/// The dynamic step controller (F6). The step attempted from t is the current ladder step h = h_cap / 2^j,
/// shortened to land exactly on the next breakpoint (two equal steps when one step would leave less than a
/// step). After a converged step the caller passes the error ratio
///   rho = |e| / (tolerance (h / duration) D),  e = h^2 (beta - 1/6) (a_{n+1} - a_n)   (F6)
/// (0 for a fixed rule): rho > 2 rejects the step (h halved until the predicted rho <= 1, rho ~ h^2), rho > 1
/// accepts it and halves h, rho <= 1/8 (h doubled would give rho <= 1/2) on kGrowAfter easy steps in a row
/// doubles h. Newton failures halve h (StepMemory). Everything depends on the model and the tolerance only,
/// never on the output times.
class StepController {
 public:
  /// Halvings from h_cap to the floor: the cap grows with the duration (duration / 200), the step the physics
  /// needs does not (a 100 s run of the bend needs ~1e-6 s after its step load, 2^-19 of the cap): 2^-30.
  static constexpr int kFloorHalvings = 30;
  explicit StepController(const StepRule& rule);
  /// The step to attempt from t when the next breakpoint is t_break (> t).
  double attempt(double t, double t_break) const;
  /// Newton failed with step h. False when the step fell below the floor.
  bool newton_failed(double h);
  enum class Verdict { accepted, rejected, floor };
  /// Newton converged with step h in `iterations` iterations and error ratio rho.
  Verdict converged(double h, double rho, int iterations);
  double step() const { return mem_.step(); }
  double floor() const { return mem_.floor(); }
  double cap() const { return rule_.h_cap; }
  long newton_cuts() const { return mem_.failures(); }
  int cuts_in_a_row() const { return mem_.failures_in_a_row(); }
  int floor_halvings() const { return mem_.floor_halvings(); }
  long rejected() const { return rejected_; }
  long accepted() const { return accepted_; }
  double smallest_step() const { return h_min_used_; }
  double largest_step() const { return h_max_used_; }
  const StepRule& rule() const { return rule_; }
  /// The rule in words, for the summary.
  std::string describe() const;

 private:
  StepRule rule_;
  StepMemory mem_;
  long rejected_ = 0, accepted_ = 0;
  double h_min_used_ = 0, h_max_used_ = 0;
};

/// Output times k * interval for k = 0 .. count() - 1, each computed directly (never by accumulation), so the
/// k-th time is the same number in every run and the schedule has no loop that a tiny interval could hang.
struct OutputSchedule {
  double interval = 0;  ///< [s]
  long n = 0;           ///< number of output times in [0, duration]
  OutputSchedule() = default;
  /// Needs count(interval_s, duration_s) below the range of long (the caller checks it first).
  OutputSchedule(double interval_s, double duration_s);
  double time(long k) const { return static_cast<double>(k) * interval; }
  /// The number of output times in [0, duration] as a double (no overflow for any interval > 0).
  static double count(double interval_s, double duration_s);
};

}  // namespace memdem::fem_ref
