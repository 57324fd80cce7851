#include "core/pi_feed_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>

namespace cncfnn::core {
namespace {

FeedControlInput input(double force, double applied, double dt = 0.008) {
  FeedControlInput in;
  in.force_n = force;
  in.reference_n = 750.0;
  in.applied_override_pct = applied;
  in.dt_s = dt;
  return in;
}

TEST(PiFeedController, VelocityFormStepsAreKpDeltaEPlusKiDtE) {
  PiFeedController pi({0.1, 2.0, 0.0, 250.0, 1.5});
  pi.reset(100.0);
  // First step: no previous error, only the integral term: 2 * 0.01 * 50 = 1.
  FeedControlOutput out = pi.step(input(700.0, 100.0, 0.01));
  EXPECT_NEAR(out.override_pct, 101.0, 1e-12);
  // Second: e 50 -> 30: 0.1 * (-20) + 2 * 0.01 * 30 = -2 + 0.6.
  out = pi.step(input(720.0, 101.0, 0.01));
  EXPECT_NEAR(out.override_pct, 99.6, 1e-12);
  EXPECT_EQ(out.phase, LearningPhase::kFrozen);
  EXPECT_EQ(pi.name(), "pi");
}

TEST(PiFeedController, ClosedLoopWithDelayedPlantSettlesOnTheReference) {
  // Plant: force = 7.5 N per % override, seen 6 steps (48 ms) late.
  PiFeedController pi({0.02, 0.5, 10.0, 200.0, 1.5});
  pi.reset(60.0);
  std::deque<double> delay(6, 60.0);
  double applied = 60.0, force = 0.0;
  for (int k = 0; k < 1500; ++k) {
    force = 7.5 * delay.front();
    delay.pop_front();
    applied = std::round(pi.step(input(force, applied)).override_pct);  // 1 % quantisation
    delay.push_back(applied);
  }
  EXPECT_NEAR(force, 750.0, 7.5);  // within one quantisation step
}

TEST(PiFeedController, AntiWindupRebasesOnTheAppliedOverride) {
  PiFeedController pi({0.0, 1.0, 0.0, 250.0, 1.5});
  pi.reset(100.0);
  // Supervisor holds the machine at 120 % while the force stays low: the
  // command never runs away from 120 by more than one step.
  double out = 0.0;
  for (int k = 0; k < 1000; ++k) out = pi.step(input(0.0, 120.0)).override_pct;
  EXPECT_LT(out, 120.0 + 1.5 + 1.0 * 0.008 * 750.0 + 1e-9);
  // Without the re-base the integral would be at 100 + 1000 * 6 = 6100 (clamped 250).
  EXPECT_LT(out, 250.0);
}

TEST(PiFeedController, SmallStepsAreNotLostToQuantisation) {
  // Integral steps of 0.2 % per call with the CNC rounding to 1 %: still climbs.
  PiFeedController pi({0.0, 0.025, 0.0, 250.0, 1.5});
  pi.reset(100.0);
  double applied = 100.0;
  for (int k = 0; k < 50; ++k) applied = std::round(pi.step(input(0.0, applied)).override_pct);
  EXPECT_NEAR(applied, 100.0 + 50 * 0.025 * 0.008 * 750.0, 1.0);
}

TEST(PiFeedController, OutputIsClampedToTheConfiguredRange) {
  PiFeedController pi({0.0, 10.0, 20.0, 150.0, 1000.0});
  pi.reset(100.0);
  double out = 0.0;
  for (int k = 0; k < 100; ++k) out = pi.step(input(0.0, out)).override_pct;
  EXPECT_DOUBLE_EQ(out, 150.0);
  for (int k = 0; k < 100; ++k) out = pi.step(input(5000.0, out)).override_pct;
  EXPECT_DOUBLE_EQ(out, 20.0);
}

TEST(PiFeedController, BadInputHoldsTheOverrideAndFlagsIt) {
  PiFeedController pi({0.02, 0.5, 10.0, 200.0, 1.5});
  pi.reset(90.0);
  const FeedControlOutput out = pi.step(input(std::numeric_limits<double>::quiet_NaN(), 90.0));
  EXPECT_DOUBLE_EQ(out.override_pct, 90.0);
  EXPECT_EQ(out.flags & kControllerFlagBadInput, kControllerFlagBadInput);
  EXPECT_EQ(pi.step(input(700.0, 90.0, 0.0)).flags & kControllerFlagBadInput, kControllerFlagBadInput);
}

TEST(PiFeedController, RejectsInvalidConfig) {
  EXPECT_THROW(PiFeedController({-1.0, 0.5, 10.0, 200.0, 1.5}), std::invalid_argument);
  EXPECT_THROW(PiFeedController({0.0, 0.5, 210.0, 200.0, 1.5}), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
