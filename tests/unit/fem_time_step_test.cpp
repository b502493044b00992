/// Unit tests of the FEM step rules (F6, F7) in fem_ref/time_step.h: the step memory, the controller's
/// landing on breakpoints and its error verdicts, the breakpoints of a model's load, the output schedule.
#include <gtest/gtest.h>

#include <cmath>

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
