/// Unit tests of the FEM step rules (F6, F7) in fem_ref/time_step.h: the step memory, the controller's
/// landing on breakpoints and its error verdicts, the breakpoints of a model's load, the output schedule; and
/// the output interpolation of rotations (F6, fem_ref/rotation.h).
#include <gtest/gtest.h>

#include <cmath>

#include "fem_ref/rotation.h"
#include "fem_ref/time_step.h"
#include "verification/fem_models.h"

using memdem::fem_ref::LoadBreakpoints;
using memdem::fem_ref::OutputSchedule;
using memdem::fem_ref::StepController;
using memdem::fem_ref::StepMemory;
using memdem::fem_ref::StepRule;

TEST(FemStepMemory, ACutIsKeptAndGrowsBackAfterEasySuccesses) {
  // Guards issue 13, 2.3: the step after a cut is the cut step (475f249 went back to the full step).
  StepMemory mem(1.0);
  ASSERT_TRUE(mem.fail());
  ASSERT_TRUE(mem.fail());
  EXPECT_EQ(mem.step(), 0.25);
  EXPECT_EQ(mem.failures_in_a_row(), 2);
  for (int k = 0; k < StepMemory::kGrowAfter - 1; ++k) {
    mem.succeed(true);
    EXPECT_EQ(mem.step(), 0.25);  // kept
  }
  mem.succeed(true);
  EXPECT_EQ(mem.step(), 0.5);  // doubled after kGrowAfter easy successes
  EXPECT_EQ(mem.failures_in_a_row(), 0);
  for (int k = 0; k < 10 * StepMemory::kGrowAfter; ++k) mem.succeed(true);
  EXPECT_EQ(mem.step(), 1.0);  // never above the nominal step
  mem.fail();
  for (int k = 0; k < 10; ++k) mem.succeed(false);  // hard successes do not grow it
  EXPECT_EQ(mem.step(), 0.5);
}

TEST(FemStepMemory, AFailureRightAfterAGrowthMakesTheNextGrowthWaitLonger) {
  StepMemory mem(1.0);
  mem.fail();  // 0.5
  for (int k = 0; k < StepMemory::kGrowAfter; ++k) mem.succeed(true);
  ASSERT_EQ(mem.step(), 1.0);
  mem.fail();  // premature growth: 0.5, and now twice the patience
  for (int k = 0; k < StepMemory::kGrowAfter; ++k) mem.succeed(true);
  EXPECT_EQ(mem.step(), 0.5);
  for (int k = 0; k < StepMemory::kGrowAfter; ++k) mem.succeed(true);
  EXPECT_EQ(mem.step(), 1.0);
}

TEST(FemStepMemory, FailsBelowTheFloor) {
  StepMemory mem(0.1);
  EXPECT_EQ(mem.floor(), std::ldexp(0.1, -StepMemory::kFloorHalvings));
  int cuts = 0;
  while (mem.fail()) ++cuts;
  EXPECT_EQ(cuts, StepMemory::kFloorHalvings);  // 12 halvings reach the floor, the 13th goes below it
  EXPECT_LT(mem.step(), mem.floor());
}

TEST(FemStepController, StepsLandOnBreakpointsWithoutSlivers) {
  StepRule r;
  r.h_cap = 0.1;
  r.duration = 1;
  const StepController c(r);
  EXPECT_EQ(c.attempt(0.0, 1.0), 0.1);
  EXPECT_EQ(c.attempt(0.0, 0.1), 0.1);              // exactly onto it
  EXPECT_EQ(c.attempt(0.0, 0.06), 0.06);            // shorter: lands on it
  EXPECT_DOUBLE_EQ(c.attempt(0.0, 0.15), 0.075);    // one step would leave a sliver of 0.05: two equal steps
  EXPECT_EQ(c.attempt(0.0, 0.2), 0.1);              // 0.2 = 2 h: two full steps
}

TEST(FemStepController, ErrorRatioRejectsShrinksAndGrowsOnTheLadder) {
  StepRule r;
  r.h_cap = 1.0;
  r.duration = 10;
  r.easy_iterations = 5;
  StepController c(r);
  // rho = 50 at h = 1: rejected; rho ~ h^2 predicts h = 1/8 (rho 0.78)
  EXPECT_EQ(c.converged(1.0, 50.0, 2), StepController::Verdict::rejected);
  EXPECT_EQ(c.step(), 0.125);
  EXPECT_EQ(c.rejected(), 1);
  // 1 < rho <= 2: accepted, halved
  EXPECT_EQ(c.converged(0.125, 1.5, 2), StepController::Verdict::accepted);
  EXPECT_EQ(c.step(), 0.0625);
  // rho <= 1/8 on kGrowAfter easy steps: doubles
  for (int k = 0; k < StepMemory::kGrowAfter; ++k)
    EXPECT_EQ(c.converged(0.0625, 0.1, 2), StepController::Verdict::accepted);
  EXPECT_EQ(c.step(), 0.125);
  // small rho but hard Newton steps: no growth
  for (int k = 0; k < 10; ++k) c.converged(0.125, 0.01, 6);
  EXPECT_EQ(c.step(), 0.125);
  EXPECT_EQ(c.smallest_step(), 0.0625);
  EXPECT_EQ(c.largest_step(), 0.125);
}

TEST(FemLoadBreakpoints, FunctionKinksJumpsAndTheDurationOnly) {
  nlohmann::json doc = fem_test::bend45(4, {1}, 1);
  doc["functions"] = {{{"id", "r"}, {"type", "ramp"}, {"t_start", 0.1}, {"t_ramp", 0.3}, {"t_end", 0.7}},
                      {{"id", "t"}, {"type", "table"}, {"points", {{0.0, 0.0}, {0.25, 1.0}, {0.25, 2.0}, {2.0, 0.0}}}},
                      {{"id", "unused"}, {"type", "step"}, {"t_start", 0.55}}};
  doc["loads"] = {{{"node", "B"}, {"force", {0, 0, 1}}, {"function", "r"}},
                  {{"node", "B"}, {"force", {1, 0, 0}}, {"function", "t"}}};
  doc["analysis"] = {{"type", "dynamic"}, {"duration", 1.0}, {"dt", "auto"}};
  const LoadBreakpoints b = memdem::fem_ref::load_breakpoints(fem_test::build(doc));
  // ramp 0.1, 0.3, 0.7; table 0.25 (a jump; 0 is the start, 2.0 is past the end); the duration. The unused
  // function's 0.55 is no breakpoint.
  EXPECT_EQ(b.times, (std::vector<double>{0.1, 0.25, 0.3, 0.7, 1.0}));
  EXPECT_EQ(b.sample_dt, 0.0);
  EXPECT_EQ(b.next_after(0.0, 0.0), 0.1);
  EXPECT_EQ(b.next_after(0.1, 0.0), 0.25);  // sitting on a breakpoint: the next one
  EXPECT_EQ(b.next_after(0.7, 0.0), 1.0);
}

TEST(FemLoadBreakpoints, GroundMotionSamplesAreBreakpoints) {
  LoadBreakpoints b;
  b.times = {0.5, 1.0};
  b.sample_dt = 0.02;
  b.sample_end = 0.5;
  EXPECT_DOUBLE_EQ(b.next_after(0.0, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(b.next_after(0.03, 0.0), 0.04);
  EXPECT_DOUBLE_EQ(b.next_after(7 * 0.02, 0.0), 0.16);  // t on sample 7 (to rounding): sample 8
  EXPECT_DOUBLE_EQ(b.next_after(0.495, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(b.next_after(0.5, 0.0), 1.0);  // after the record, only the function breakpoints
}

TEST(FemOutputSchedule, TimesAreCountedNotSummedAndATinyIntervalIsCountedWithoutOverflow) {
  // Guards issue 13, 3 (the 1e-30 s output interval that hung 475f249's `next_out += interval` loop).
  const OutputSchedule s(0.001, 0.3);
  EXPECT_EQ(s.n, 301);  // 0.3 / 0.001 = 299.99999999999994: the rounding does not drop the last time
  EXPECT_EQ(s.time(300), 300 * 0.001);
  EXPECT_DOUBLE_EQ(OutputSchedule::count(1e-30, 1e-3), 1e27 + 1);
}

namespace {
/// A smooth motion with a turning axis, R(t) = exp(S(1.3 t e_x)) exp(S(0.7 t^2 e_z + 0.2 t e_y)).
Eigen::Quaterniond motion(double t) {
  using memdem::fem_ref::quat_exp;
  return quat_exp(Eigen::Vector3d(1.3 * t, 0, 0)) * quat_exp(Eigen::Vector3d(0, 0.2 * t, 0.7 * t * t));
}
/// Its body angular velocity by central differences (error ~ 1e-11 at e = 1e-5).
Eigen::Vector3d body_spin(double t) {
  const double e = 1e-5;
  return memdem::fem_ref::quat_log(motion(t - e).conjugate() * motion(t + e)) / (2 * e);
}
/// Largest rotation error of the interpolation over s in [0, 1] for a step h from t0.
double hermite_error(double t0, double h) {
  double err = 0;
  for (int k = 0; k <= 10; ++k) {
    const double s = 0.1 * k;
    Eigen::Quaterniond q;
    Eigen::Vector3d W;
    memdem::fem_ref::hermite_rotation(motion(t0), body_spin(t0), motion(t0 + h), body_spin(t0 + h), h, s, q, W);
    err = std::max(err, memdem::fem_ref::quat_log(motion(t0 + s * h).conjugate() * q).norm());
  }
  return err;
}
}  // namespace

TEST(FemOutputInterpolation, HermiteRotationIsFourthOrderAndExactAtConstantSpin) {
  // The F6 output interpolation of rotations (history, VTK between step ends): a turning axis is followed to
  // fourth order in the step, a constant body spin exactly.
  const double e1 = hermite_error(0.3, 0.2), e2 = hermite_error(0.3, 0.1);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3) << e1 << " " << e2;
  EXPECT_LT(e2, 1e-4);
  const Eigen::Vector3d W(0.3, -1.1, 2.0);
  const Eigen::Quaterniond q0 = memdem::fem_ref::quat_exp(Eigen::Vector3d(0.4, 0.1, -0.2));
  const double h = 0.25;
  Eigen::Quaterniond q;
  Eigen::Vector3d Wi;
  memdem::fem_ref::hermite_rotation(q0, W, q0 * memdem::fem_ref::quat_exp(h * W), W, h, 0.37, q, Wi);
  EXPECT_LT(memdem::fem_ref::quat_log((q0 * memdem::fem_ref::quat_exp(0.37 * h * W)).conjugate() * q).norm(), 1e-14);
  EXPECT_LT((Wi - W).norm(), 1e-13);
}
