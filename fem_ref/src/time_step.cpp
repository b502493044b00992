/// The FEM reference's step rules (F6, F7) and output schedule; see fem_ref/time_step.h.

#include "fem_ref/time_step.h"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>

namespace memdem::fem_ref {

double LoadBreakpoints::next_after(double t, double tol) const {
  const auto it = std::upper_bound(times.begin(), times.end(), t + tol);
  double next = it == times.end() ? times.back() : *it;
  auto grid = [&](double start, double dt, double end) {
    if (!(dt > 0) || !(t + tol < end)) return;
    if (t + tol < start) {
      next = std::min(next, start);
      return;
    }
    // t / dt carries a few ulps of rounding at a sample time; the slack (1e-9 of a sample) keeps a step that
    // has just landed on sample k from being sent to k again.
    const double k = std::floor((t + tol - start) / dt + 1e-9);
    next = std::min(next, std::min(start + (k + 1) * dt, end));
  };
  grid(sample_start, sample_dt, sample_end);
  for (const Samples& s : more_samples) grid(s.start, s.dt, s.end);
  return next;
}

double LoadBreakpoints::min_sample_dt() const {
  double h = sample_dt;
  for (const Samples& s : more_samples)
    if (s.dt > 0) h = h > 0 ? std::min(h, s.dt) : s.dt;
  return h;
}

LoadBreakpoints load_breakpoints(const model::Model& m) {
  LoadBreakpoints b;
  const double T = m.analysis.duration;
  std::vector<bool> used(m.functions.size(), false);
  for (const auto& ld : m.loads)
    if (ld.function >= 0) used[static_cast<std::size_t>(ld.function)] = true;
  for (std::size_t i = 0; i < m.functions.size(); ++i) {
    if (!used[i]) continue;
    const model::TimeFunction& f = m.functions[i];
    switch (f.type) {
      case model::FunctionType::constant:
        break;
      case model::FunctionType::ramp:
        b.times.insert(b.times.end(), {f.t_start, f.t_ramp});
        if (f.t_end) b.times.push_back(*f.t_end);
        break;
      case model::FunctionType::step:
        b.times.push_back(f.t_start);
        if (f.t_end) b.times.push_back(*f.t_end);
        break;
      case model::FunctionType::table:
        for (const auto& p : f.points) b.times.push_back(p[0]);
        break;
    }
  }
  for (const model::GroundMotion& g : m.ground_motions) {
    if (!(g.dt > 0) || g.acc.size() < 2) continue;
    const LoadBreakpoints::Samples s{g.time_shift, g.dt,
                                     std::min(g.time_shift + std::min(g.duration, static_cast<double>(g.acc.size() - 1) * g.dt), T)};
    if (b.sample_dt > 0) {
      b.more_samples.push_back(s);
    } else {
      b.sample_start = s.start;
      b.sample_dt = s.dt;
      b.sample_end = s.end;
    }
    b.times.push_back(s.start);  // the record starts (a jump from zero to its first sample)
    b.times.push_back(s.end);    // the record ends (or is cut): the acceleration may jump to zero
  }
  b.times.push_back(T);
  b.times.erase(std::remove_if(b.times.begin(), b.times.end(), [&](double t) { return !(t > 0 && t <= T); }),
                b.times.end());
  std::sort(b.times.begin(), b.times.end());
  b.times.erase(std::unique(b.times.begin(), b.times.end()), b.times.end());
  return b;
}

double function_peak(const model::TimeFunction& f) {
  switch (f.type) {
    case model::FunctionType::constant:
    case model::FunctionType::ramp:
    case model::FunctionType::step:
      return std::abs(f.value);
    case model::FunctionType::table: {
      double p = 0;
      for (const auto& pt : f.points) p = std::max(p, std::abs(pt[1]));
      return p;
    }
  }
  return 0;
}

// ---- StepMemory (F7) ----

StepMemory::StepMemory(double nominal, int floor_halvings)
    : nominal_(nominal), h_(nominal), floor_(std::ldexp(nominal, -floor_halvings)), floor_halvings_(floor_halvings) {}

bool StepMemory::fail() {
  ++failures_;
  ++in_a_row_;
  // a failure soon after a growth: the grown step was premature, wait longer before the next growth;
  // a failure long after it: a new difficulty, the normal patience
  grow_after_ = since_growth_ < grow_after_ ? std::min(2 * grow_after_, kGrowAfterMax) : kGrowAfter;
  streak_ = 0;
  since_growth_ = kGrowAfterMax;
  h_ *= 0.5;
  return h_ >= floor_;
}

bool StepMemory::shrink() {
  streak_ = 0;
  if (0.5 * h_ < floor_) return false;
  h_ *= 0.5;
  return true;
}

void StepMemory::succeed(bool may_grow) {
  in_a_row_ = 0;
  if (since_growth_ < kGrowAfterMax) ++since_growth_;
  if (!may_grow || h_ >= nominal_) {
    streak_ = 0;
    return;
  }
  if (++streak_ >= grow_after_) {
    h_ = std::min(2 * h_, nominal_);
    streak_ = 0;
    since_growth_ = 0;
  }
}

// ---- StepController (F6) ----

namespace {
/// Relative slack for "the step reaches the breakpoint" (round-off of t, never a physical length).
constexpr double kLandingSlack = 1e-9;
/// rho above this rejects a converged step (halving the step reduces rho ~ h^2 by 4).
constexpr double kRejectRatio = 2.0;
/// rho at most this lets the step double (then rho <= 4 x this = 1/2: a margin against rejecting next step).
constexpr double kGrowRatio = 0.125;
}  // namespace

StepController::StepController(const StepRule& rule) : rule_(rule), mem_(rule.h_cap, kFloorHalvings) {}

double StepController::attempt(double t, double t_break) const {
  const double h = mem_.step(), r = t_break - t;
  if (r <= h * (1 + kLandingSlack)) return r;
  if (r < 2 * h) return 0.5 * r;  // two equal steps instead of a step and a sliver
  return h;
}

bool StepController::newton_failed(double h) {
  // the attempted step may be a landing step shorter than the ladder step: halve from what failed
  while (mem_.step() > h * (1 + kLandingSlack)) mem_.shrink();
  return mem_.fail();
}

StepController::Verdict StepController::converged(double h, double rho, int iterations) {
  if (rule_.adaptive && rho > kRejectRatio) {
    ++rejected_;
    // the ladder step that predicts rho <= 1 (rho ~ h^2 at fixed D)
    while (mem_.step() > h * (1 + kLandingSlack) || rho * std::pow(mem_.step() / h, 2) > 1)
      if (!mem_.shrink()) return Verdict::floor;
    return Verdict::rejected;
  }
  ++accepted_;
  h_min_used_ = accepted_ == 1 ? h : std::min(h_min_used_, h);
  h_max_used_ = std::max(h_max_used_, h);
  const double rho_at_step = rho * std::pow(mem_.step() / h, 2);  // predicted at the ladder step
  if (rule_.adaptive && rho_at_step > 1) {
    mem_.succeed(false);
    while (rho * std::pow(mem_.step() / h, 2) > 1)
      if (!mem_.shrink()) break;  // accepted; the next step (at the floor) decides
    return Verdict::accepted;
  }
  const bool easy = iterations <= rule_.easy_iterations && (!rule_.adaptive || rho_at_step <= kGrowRatio);
  mem_.succeed(easy);
  return Verdict::accepted;
}

std::string StepController::describe() const {
  if (!rule_.adaptive)
    return fmt::format("fixed step {:.6g} s (the given dt), shortened to land on every load breakpoint and "
                       "record sample; Newton cuts kept, grown back x2 after easy steps",
                       rule_.h_cap);
  return fmt::format(
      "adaptive (F6): Zienkiewicz-Xie local error e = h^2 (beta - 1/6) (a_n+1 - a_n), largest over the vertices "
      "of max(|e_u|, L_v |e_theta|), <= time_tolerance (h / duration) x the response scale (largest so far, static "
      "estimate) with time_tolerance {:.3g}; steps h_cap / 2^j "
      "with h_cap {:.6g} s, landing on every load breakpoint and record sample; floor {:.6g} s",
      rule_.tolerance, rule_.h_cap, mem_.floor());
}

// ---- output schedule ----

double OutputSchedule::count(double interval_s, double duration_s) {
  // 1e-9: duration / interval carries rounding (0.3 / 0.001 = 299.99999999999994)
  return std::floor(duration_s / interval_s + 1e-9) + 1;
}

OutputSchedule::OutputSchedule(double interval_s, double duration_s)
    : interval(interval_s), n(static_cast<long>(count(interval_s, duration_s))) {}

}  // namespace memdem::fem_ref
