#include "core/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

constexpr double kDt = 0.001;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Drives the supervisor one cycle at a time with a synthetic, noisy signal.
class SupervisorHarness {
 public:
  explicit SupervisorHarness(SafetySupervisorConfig cfg = {}) : sup_(cfg) {}

  SupervisorInput in{};
  FeedControlOutput ctrl{};
  SupervisorAssessment last_assessment{};
  SupervisorCommand last{};

  SupervisorCommand cycle() {
    SupervisorInput x = in;
    x.dt_s = kDt;
    // A live sensor always shows some spread and small changes.
    if (x.raw_spread_n == 0.0) x.raw_spread_n = 5.0;
    last_assessment = sup_.assess(x);
    last = sup_.command(ctrl);
    return last;
  }
  SupervisorCommand run(int cycles) {
    for (int i = 0; i < cycles; ++i) cycle();
    return last;
  }
  // Puts the supervisor in kControl with the controller asking `pct`.
  void settle_in_control(double force_n = 700.0, double pct = 100.0) {
    in.cycle_running = true;
    in.fresh = true;
    in.force_n = force_n;
    in.raw_force_n = force_n;
    ctrl.override_pct = pct;
    run(1000);
    ASSERT_EQ(last.mode, SupervisorMode::kControl);
  }
  SafetySupervisor& sup() { return sup_; }

 private:
  SafetySupervisor sup_;
};

TEST(SafetySupervisor, ClampsControllerRequestToFminAndFmax) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 500.0);
  EXPECT_EQ(h.last.override_pct, 150);
  EXPECT_NE(h.last.flags & kSupFlagClampedMax, 0u);
  h.ctrl.override_pct = 1.0;
  h.run(1000);
  EXPECT_EQ(h.last.override_pct, 40);
  EXPECT_NE(h.last.flags & kSupFlagClampedMin, 0u);
}

TEST(SafetySupervisor, SlewLimitsTheRiseToTheConfiguredRate) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 50.0);
  ASSERT_EQ(h.last.override_pct, 50);
  h.ctrl.override_pct = 150.0;
  h.run(100);  // 0.1 s at 200 %/s = 20 %
  EXPECT_NEAR(h.last.override_unquantised_pct, 70.0, 1e-9);
  EXPECT_NE(h.last.flags & kSupFlagSlewLimited, 0u);
}

TEST(SafetySupervisor, QuantisesTheCommandToWholePercent) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 87.4);
  EXPECT_EQ(h.last.override_pct, 87);
  h.ctrl.override_pct = 87.6;
  h.run(10);
  EXPECT_EQ(h.last.override_pct, 88);
  EXPECT_DOUBLE_EQ(h.last.override_unquantised_pct, 87.6);
}

TEST(SafetySupervisor, NoProgramMeansIdleFeedAndNoLearning) {
  SupervisorHarness h;
  h.in.fresh = true;
  h.in.force_n = 900.0;  // even with force: no program, no control
  h.run(10);
  EXPECT_EQ(h.last.mode, SupervisorMode::kIdle);
  EXPECT_FALSE(h.last_assessment.learning_allowed);
  EXPECT_EQ(h.last.override_pct, 100);
}

TEST(SafetySupervisor, AirCutUsesIdleFeedAndFreezesLearning) {
  SafetySupervisorConfig cfg;
  cfg.idle_override_pct = 120.0;
  SupervisorHarness h(cfg);
  h.in.cycle_running = true;
  h.in.fresh = true;
  h.in.force_n = 10.0;
  h.ctrl.override_pct = 60.0;
  h.run(500);
  EXPECT_EQ(h.last.mode, SupervisorMode::kAirCut);
  EXPECT_FALSE(h.last_assessment.learning_allowed);
  EXPECT_FALSE(h.last_assessment.run_controller);
  EXPECT_EQ(h.last.override_pct, 120);
}

TEST(SafetySupervisor, EntryFeedFirstThenBumplessHandOverToTheController) {
  SupervisorHarness h;  // FENT 80 %, entry 0.1 s, debounce 4 ms
  h.in.cycle_running = true;
  h.in.fresh = true;
  h.in.force_n = 10.0;
  h.run(100);
  h.in.force_n = 600.0;
  h.run(5);
  EXPECT_EQ(h.last.mode, SupervisorMode::kEntry);
  h.run(90);
  EXPECT_EQ(h.last.mode, SupervisorMode::kEntry);
  EXPECT_EQ(h.last.override_pct, 80);
  EXPECT_FALSE(h.last_assessment.learning_allowed);
  bool reset_seen = false;
  for (int i = 0; i < 20 && !reset_seen; ++i) {
    h.cycle();
    if (h.last_assessment.reset_controller) {
      reset_seen = true;
      EXPECT_EQ(h.last_assessment.mode, SupervisorMode::kControl);
      EXPECT_NEAR(h.last_assessment.reset_override_pct, 80.0, 1e-9);
      EXPECT_TRUE(h.last_assessment.learning_allowed);
    }
  }
  EXPECT_TRUE(reset_seen);
}

TEST(SafetySupervisor, CutDetectionHasHysteresisAndDebounce) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  h.in.force_n = 100.0;  // below cut_on, above cut_off: still cutting
  h.run(50);
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl);
  h.in.force_n = 10.0;
  h.run(2);  // shorter than the debounce
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl);
  h.run(5);
  EXPECT_EQ(h.last.mode, SupervisorMode::kAirCut);
}

TEST(SafetySupervisor, OverloadCutsToFminAtOnceThenFeedHoldWhenItPersists) {
  SupervisorHarness h;  // overload 1500 N, persist 50 ms, reaction feed hold
  h.settle_in_control(700.0, 120.0);
  h.in.force_n = 1600.0;
  h.cycle();
  EXPECT_EQ(h.last.mode, SupervisorMode::kOverload);
  EXPECT_EQ(h.last.override_pct, 40);  // no slew on the way down
  EXPECT_FALSE(h.last.feed_hold);
  EXPECT_NE(h.last.new_events & kSupFlagOverload, 0u);
  h.run(60);
  EXPECT_TRUE(h.last.feed_hold);
  EXPECT_EQ(h.last.mode, SupervisorMode::kFeedHold);
  EXPECT_EQ(h.sup().event_count(kSupFlagOverloadFeedHold), 1u);
  // Latched while the program runs, even when the force drops.
  h.in.force_n = 100.0;
  h.run(100);
  EXPECT_TRUE(h.last.feed_hold);
  // Ending the program clears the latch.
  h.in.cycle_running = false;
  h.run(1);
  EXPECT_FALSE(h.last.feed_hold);
  EXPECT_EQ(h.last.mode, SupervisorMode::kIdle);
}

TEST(SafetySupervisor, OverloadCutOnlyReactionReleasesBelowTheReleaseForce) {
  SafetySupervisorConfig cfg;
  cfg.overload_reaction = OverloadReaction::kCutOnly;
  SupervisorHarness h(cfg);
  h.settle_in_control(700.0, 120.0);
  h.in.force_n = 1600.0;
  h.run(500);
  EXPECT_EQ(h.last.mode, SupervisorMode::kOverload);
  EXPECT_FALSE(h.last.feed_hold);
  h.in.force_n = 1300.0;  // between release and limit: still overloaded
  h.run(5);
  EXPECT_EQ(h.last.mode, SupervisorMode::kOverload);
  h.in.force_n = 1000.0;
  h.cycle();
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl);
  EXPECT_TRUE(h.last_assessment.reset_controller);
  EXPECT_NEAR(h.last_assessment.reset_override_pct, 40.0, 1e-9);
}

// Feeds tooth peaks every `period` cycles.
void feed_teeth(SupervisorHarness& h, int teeth, double peak_n, int period = 12) {
  for (int t = 0; t < teeth; ++t) {
    for (int i = 0; i < period; ++i) {
      h.in.tooth_peak_valid = i == period - 1;
      h.in.tooth_peak_n = peak_n;
      h.cycle();
    }
  }
  h.in.tooth_peak_valid = false;
}

TEST(SafetySupervisor, ToothForceSpikeIsBreakageFeedHoldAndEvent) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  feed_teeth(h, 20, 800.0);
  EXPECT_FALSE(h.last.feed_hold);
  feed_teeth(h, 1, 2100.0);
  EXPECT_TRUE(h.last.feed_hold);
  EXPECT_NE(h.last.flags & kSupFlagToolBreakage, 0u);
  EXPECT_EQ(h.sup().event_count(kSupFlagToolBreakage), 1u);
}

TEST(SafetySupervisor, IsolatedToothCollapseIsBreakage) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  feed_teeth(h, 20, 800.0);
  feed_teeth(h, 1, 100.0);  // one tooth cuts nothing...
  EXPECT_FALSE(h.last.feed_hold);
  feed_teeth(h, 1, 900.0);  // ...the next cuts normally (double chip)
  EXPECT_TRUE(h.last.feed_hold);
  EXPECT_NE(h.last.flags & kSupFlagToolBreakage, 0u);
}

TEST(SafetySupervisor, SteadyDeclineAtToolExitIsNotBreakage) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  feed_teeth(h, 20, 800.0);
  for (double peak = 800.0; peak > 0.0; peak -= 100.0) feed_teeth(h, 1, peak);
  feed_teeth(h, 3, 0.0);
  EXPECT_FALSE(h.last.feed_hold);
  EXPECT_EQ(h.sup().event_count(kSupFlagToolBreakage), 0u);
}

TEST(SafetySupervisor, GradualDepthStepIsNotBreakage) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  feed_teeth(h, 20, 800.0);
  feed_teeth(h, 20, 1400.0);  // axial depth step: well below the spike ratio
  feed_teeth(h, 20, 500.0);
  EXPECT_FALSE(h.last.feed_hold);
}

// One sensor fault injected through the input; returns the supervisor after it.
struct FaultCase {
  const char* name;
  std::uint32_t flag;
  void (*inject)(SupervisorInput&);
};

class SensorFaultReaction : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SensorFaultReaction, NeverRaisesHoldsRampsToFloorThenFeedHoldAndRecovers) {
  const FaultCase fc = GetParam();
  SupervisorHarness h;  // hold 20 ms, ramp 200 %/s, feed hold 0.5 s, recover 50 ms
  h.settle_in_control(700.0, 120.0);
  const SupervisorInput good = h.in;
  h.ctrl.override_pct = 150.0;  // the controller asks for more: must be ignored
  fc.inject(h.in);
  int prev = h.last.override_pct;
  bool saw_hold = false;
  bool saw_ramp = false;
  // hold 20 ms + ramp 120 -> 40 % at 200 %/s = 0.42 s; feed hold at 0.5 s
  // (flatline is detected 50 ms late).
  for (int i = 0; i < 480; ++i) {
    h.cycle();
    ASSERT_LE(h.last.override_pct, prev) << fc.name << " raised the override at cycle " << i;
    prev = h.last.override_pct;
    saw_hold |= (h.last.flags & kSupFlagFaultHold) != 0;
    saw_ramp |= (h.last.flags & kSupFlagFaultRamp) != 0;
    EXPECT_FALSE(h.last_assessment.learning_allowed);
  }
  EXPECT_TRUE(saw_hold) << fc.name;
  EXPECT_TRUE(saw_ramp) << fc.name;
  EXPECT_EQ(h.last.mode, SupervisorMode::kSensorFault) << fc.name;
  EXPECT_NE(h.last.flags & fc.flag, 0u) << fc.name;
  EXPECT_EQ(h.last.override_pct, 40) << fc.name;  // at the floor
  EXPECT_FALSE(h.last.feed_hold) << fc.name;
  h.run(100);
  EXPECT_TRUE(h.last.feed_hold) << fc.name;
  EXPECT_NE(h.last.flags & kSupFlagFaultFeedHold, 0u);
  EXPECT_EQ(h.sup().event_count(fc.flag), 1u) << fc.name;

  // Good signal again: still held until the recovery time, then control resumes.
  h.in = good;
  h.cycle();
  EXPECT_EQ(h.last.mode, SupervisorMode::kSensorFault) << fc.name;
  EXPECT_LE(h.last.override_pct, 40);
  h.run(100);
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl) << fc.name;
  EXPECT_FALSE(h.last.feed_hold);
  EXPECT_EQ(h.sup().event_count(kSupFlagFaultRecovered), 1u);
  h.run(1000);
  EXPECT_EQ(h.last.override_pct, 150) << fc.name;  // back up, under the slew limit
}

INSTANTIATE_TEST_SUITE_P(
    AllSensorFaults, SensorFaultReaction,
    ::testing::Values(
        FaultCase{"stale", kSupFlagSensorStale, [](SupervisorInput& x) { x.fresh = false; }},
        FaultCase{"nan", kSupFlagSensorNotFinite, [](SupervisorInput& x) { x.force_n = kNaN; }},
        FaultCase{"inf", kSupFlagSensorNotFinite,
                  [](SupervisorInput& x) { x.raw_force_n = std::numeric_limits<double>::infinity(); }},
        FaultCase{"rail", kSupFlagSensorRail,
                  [](SupervisorInput& x) { x.sensor_causes = kSensorCauseRail; }},
        FaultCase{"wrong_channel", kSupFlagSensorWrongChannel,
                  [](SupervisorInput& x) { x.sensor_causes = kSensorCauseWrongChannel; }},
        FaultCase{"other", kSupFlagSensorOther,
                  [](SupervisorInput& x) { x.sensor_causes = kSensorCauseOther; }},
        FaultCase{"flatline", kSupFlagSensorFlatline, [](SupervisorInput& x) { x.raw_spread_n = 1e-6; }}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(SafetySupervisor, CyclesWithoutAFrameNeitherPauseTheFaultRampNorCountTowardsRecovery) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 120.0);
  // Bad frames (CRC) with a cycle without any frame between them.
  for (int i = 0; i < 480; ++i) {
    const bool frame = i % 2 == 0;
    h.in.fresh = frame;
    h.in.sensor_causes = frame ? kSensorCauseOther : kSensorCauseNone;
    h.cycle();
    ASSERT_EQ(h.last.mode, SupervisorMode::kSensorFault) << "cycle " << i;
  }
  // Same schedule as a continuous fault: hold 20 ms, 120 -> 40 % at 200 %/s.
  EXPECT_EQ(h.last.override_pct, 40);
}

TEST(SafetySupervisor, ImplausibleRateOfChangeIsASensorFault) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 120.0);
  h.in.raw_force_n = 700.0 + 6000.0;  // 6 kN in 1 ms > 5 kN/ms
  h.cycle();
  EXPECT_EQ(h.last.mode, SupervisorMode::kSensorFault);
  EXPECT_NE(h.last.flags & kSupFlagSensorRate, 0u);
  h.in.raw_force_n = 700.0 + 6000.0 + 100.0;  // then plausible again
  h.run(60);
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl);
}

TEST(SafetySupervisor, StaleShorterThanTimeoutHoldsWithoutAFault) {
  SupervisorHarness h;  // stale timeout 5 ms
  h.settle_in_control(700.0, 90.0);
  h.ctrl.override_pct = 150.0;
  h.in.fresh = false;
  h.run(3);
  EXPECT_EQ(h.last.mode, SupervisorMode::kControl);
  EXPECT_FALSE(h.last_assessment.run_controller);
  EXPECT_EQ(h.last.override_pct, 90);
  EXPECT_NE(h.last.flags & kSupFlagSuspectHold, 0u);
  EXPECT_EQ(h.last.new_events, 0u);  // not an event
  h.in.fresh = true;
  h.cycle();
  EXPECT_TRUE(h.last_assessment.run_controller);
  EXPECT_EQ(h.sup().event_count(kSupFlagSensorStale), 0u);
}

TEST(SafetySupervisor, NonFiniteControllerOutputHoldsAndRevertsTheModel) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 95.0);
  h.ctrl.override_pct = kNaN;
  h.cycle();
  EXPECT_EQ(h.last.override_pct, 95);
  EXPECT_TRUE(h.last.revert_model);
  EXPECT_NE(h.last.flags & kSupFlagControllerInvalid, 0u);
  h.ctrl.override_pct = 95.0;
  h.cycle();
  EXPECT_TRUE(h.last_assessment.reset_controller);  // the reverted model starts bumpless
  EXPECT_FALSE(h.last.revert_model);
}

TEST(SafetySupervisor, GrowingCostRevertsTheModel) {
  SupervisorHarness h;  // E > 50 for 0.2 s
  h.settle_in_control(700.0, 100.0);
  h.ctrl.cost = 80.0;
  h.run(150);
  EXPECT_EQ(h.sup().event_count(kSupFlagLearningDiverged), 0u);
  bool reverted = false;
  for (int i = 0; i < 100 && !reverted; ++i) reverted = h.cycle().revert_model;
  EXPECT_TRUE(reverted);
  EXPECT_EQ(h.sup().event_count(kSupFlagLearningDiverged), 1u);
}

TEST(SafetySupervisor, RepeatedRejectedUpdatesRevertTheModel) {
  SupervisorHarness h;  // 20 rejected updates within 0.2 s
  h.settle_in_control(700.0, 100.0);
  h.ctrl.flags = kControllerFlagUpdateRejected;
  h.run(19);
  EXPECT_EQ(h.sup().event_count(kSupFlagLearningDiverged), 0u);
  EXPECT_TRUE(h.cycle().revert_model);
}

TEST(SafetySupervisor, OccasionalRejectedUpdatesDoNotRevert) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  for (int i = 0; i < 5000; ++i) {
    h.ctrl.flags = i % 50 == 0 ? kControllerFlagUpdateRejected : kControllerFlagNone;
    h.cycle();
  }
  EXPECT_EQ(h.sup().event_count(kSupFlagLearningDiverged), 0u);
}

TEST(SafetySupervisor, ParameterGuardsActingAreNotDivergence) {
  SupervisorHarness h;
  h.settle_in_control(700.0, 100.0);
  h.ctrl.flags = kControllerFlagParamClamped | kControllerFlagRateLimited;
  h.run(5000);
  EXPECT_EQ(h.sup().event_count(kSupFlagLearningDiverged), 0u);
}

TEST(SafetySupervisor, EachEventIsCountedOncePerRisingEdge) {
  SafetySupervisorConfig cfg;
  cfg.overload_reaction = OverloadReaction::kCutOnly;
  SupervisorHarness h(cfg);
  h.settle_in_control(700.0, 100.0);
  for (int k = 0; k < 3; ++k) {
    h.in.force_n = 1600.0;
    h.run(20);
    h.in.force_n = 700.0;
    h.run(20);
  }
  EXPECT_EQ(h.sup().event_count(kSupFlagOverload), 3u);
  EXPECT_EQ(h.sup().event_count(kSupFlagClampedMin), 0u);  // not an event kind
}

TEST(SafetySupervisor, RejectsInconsistentConfigNamingTheField) {
  SafetySupervisorConfig cfg;
  cfg.override_min_pct = 160.0;
  try {
    SafetySupervisor s(cfg);
    FAIL() << "accepted FMIN > FMAX";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("override_min_pct"), std::string::npos) << e.what();
  }
  cfg = {};
  cfg.cut_off_force_n = 200.0;
  EXPECT_THROW(SafetySupervisor{cfg}, std::invalid_argument);
  cfg = {};
  cfg.idle_override_pct = 300.0;
  EXPECT_THROW(SafetySupervisor{cfg}, std::invalid_argument);
}

TEST(SafetySupervisor, FlagNamesAreStable) {
  EXPECT_STREQ(supervisor_flag_name(kSupFlagOverload), "overload");
  EXPECT_STREQ(supervisor_flag_name(kSupFlagSuspectHold), "suspect_hold");
  EXPECT_STREQ(supervisor_flag_name(kSupFlagOverload | kSupFlagSensorRail), "");
  EXPECT_STREQ(to_string(SupervisorMode::kSensorFault), "sensor_fault");
}

}  // namespace
}  // namespace cncfnn::core
