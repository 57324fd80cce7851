// The one control cycle, stepped directly with scripted HAL data: what it
// sends to the CNC, when the controller steps, and how a failed write or a
// bad CNC link reaches the supervisor.

#include "control/control_cycle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/constant_feed_controller.hpp"
#include "core/pi_feed_controller.hpp"

namespace cncfnn::control {
namespace {

constexpr std::int64_t kLoopNs = 1'000'000;

// A steady cut: ten samples per 1 ms period at a constant resultant force.
class ScriptedCut {
 public:
  explicit ScriptedCut(double force_n) : force_n_(force_n) { cnc_.cycle_running = true; }
  void set_force(double force_n) { force_n_ = force_n; }

  CycleOutput step(ControlCycle& cycle, hal::Status cnc_status = hal::Status::kOk) {
    t_ns_ += kLoopNs;
    block_.count = 10;
    for (std::size_t i = 0; i < block_.count; ++i) {
      block_.samples[i] = {force_n_, 0.0, 0.0, t_ns_ - static_cast<std::int64_t>(9 - i) * 100'000};
    }
    block_.t_ns = t_ns_;
    block_.fault_flags = hal::kSensorFaultNone;
    CycleInput in;
    in.timing = {t_ns_, kLoopNs, n_++};
    in.force = &block_;
    in.force_status = hal::Status::kOk;
    in.cnc = &cnc_;
    in.cnc_status = cnc_status;
    const CycleOutput out = cycle.step(in);
    cnc_.applied_override_pct = out.command.override_pct;  // an ideal CNC latches what it is sent
    return out;
  }

 private:
  double force_n_;
  hal::ForceBlock block_{};
  hal::CncState cnc_{};
  std::int64_t t_ns_ = 0;
  std::uint64_t n_ = 0;
};

ControlCycleConfig lowpass_config() {
  ControlCycleConfig c;
  c.conditioning.mode = core::ConditioningMode::kLowPass;  // the force is the samples' value at once
  c.conditioning.lowpass_cutoff_hz = 200.0;
  c.supervisor.flatline_band_n = 0.0;  // a scripted constant force is not a dead sensor here
  return c;
}

TEST(ControlCycle, PassThroughSendsTheControllersRequestBeyondTheSupervisorsLimits) {
  ControlCycleConfig c = lowpass_config();
  core::ConstantFeedController constant(core::ConstantFeedControllerConfig{200.0});  // above FMAX 150
  c.supervision = Supervision::kPassThrough;
  ControlCycle pass(c, constant, nullptr);
  c.supervision = Supervision::kSupervised;
  ControlCycle supervised(c, constant, nullptr);
  ScriptedCut a(600.0), b(600.0);
  CycleOutput pa, sb;
  for (int i = 0; i < 2000; ++i) {
    pa = a.step(pass);
    sb = b.step(supervised);
  }
  EXPECT_EQ(pa.command.override_pct, 200);
  EXPECT_FALSE(pa.command.feed_hold);
  EXPECT_EQ(sb.command.override_pct, 150);
  EXPECT_NE(sb.supervisor.flags & core::kSupFlagClampedMax, 0u);
}

TEST(ControlCycle, ControllerStepsOncePerControllerPeriodWhileCutting) {
  ControlCycleConfig c = lowpass_config();
  c.controller.period_us = 8000;
  core::ConstantFeedController constant(core::ConstantFeedControllerConfig{100.0});
  ControlCycle cycle(c, constant, nullptr);
  ScriptedCut cut(600.0);
  int guard = 0;
  while (cut.step(cycle).supervisor.mode != core::SupervisorMode::kControl) ASSERT_LT(++guard, 1000);
  const std::uint64_t before = cycle.counters().controller_steps.load();
  int stepped = 0;
  for (int i = 0; i < 800; ++i) stepped += cut.step(cycle).stepped ? 1 : 0;
  EXPECT_GE(stepped, 99);  // 800 ms at 8 ms
  EXPECT_LE(stepped, 101);
  EXPECT_EQ(cycle.counters().controller_steps.load() - before, static_cast<std::uint64_t>(stepped));
}

TEST(ControlCycle, FailedOverrideWriteIsASensorFaultOnTheNextCycleAndNeverRaisesTheOverride) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);  // far below the 750 N reference: the PI wants to raise
  CycleOutput o;
  for (int i = 0; i < 1000; ++i) o = cut.step(cycle);
  ASSERT_EQ(o.supervisor.mode, core::SupervisorMode::kControl);
  const std::int32_t before = o.command.override_pct;
  cycle.note_write(hal::Status::kFault);  // the CNC did not take the last command
  o = cut.step(cycle);
  EXPECT_NE(o.supervisor.flags & core::kSupFlagSensorOther, 0u);
  EXPECT_LE(o.command.override_pct, before);
  for (int i = 0; i < 700; ++i) {  // every write keeps failing: hold, ramp to FMIN, feed hold
    cycle.note_write(hal::Status::kFault);
    o = cut.step(cycle);
    EXPECT_LE(o.command.override_pct, before);
  }
  EXPECT_TRUE(o.command.feed_hold);
}

TEST(ControlCycle, StaleCncLinkHoldsAndRampsDownLikeABadSensor) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);
  CycleOutput o;
  for (int i = 0; i < 1000; ++i) o = cut.step(cycle);
  const std::int32_t before = o.command.override_pct;
  for (int i = 0; i < 100; ++i) {
    o = cut.step(cycle, hal::Status::kStale);
    EXPECT_LE(o.command.override_pct, before);
  }
  EXPECT_NE(o.supervisor.flags & (core::kSupFlagFaultHold | core::kSupFlagFaultRamp), 0u);
}

// At 300 N against 750 N the PI sits at FMAX 150 %: a cut to switch off.
CycleOutput run_to_fmax(ControlCycle& cycle, ScriptedCut& cut) {
  CycleOutput o;
  for (int i = 0; i < 1500; ++i) o = cut.step(cycle);
  EXPECT_EQ(o.supervisor.mode, core::SupervisorMode::kControl);
  EXPECT_EQ(o.command.override_pct, 150);
  return o;
}

TEST(ControlCycle, DisableRampsTheOverrideTo100AtTheSlewLimitWithoutFeedHoldAndFreezesLearning) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);
  CycleOutput o = run_to_fmax(cycle, cut);
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kDisable, 0.0}));
  const double max_step = c.supervisor.slew_up_pct_per_s * 1e-3 + 1.0;  // per 1 ms cycle, plus the 1 % quantum
  std::int32_t prev = o.command.override_pct;
  const std::uint64_t steps = cycle.counters().controller_steps.load();
  for (int i = 0; i < 1000; ++i) {
    o = cut.step(cycle);
    EXPECT_FALSE(o.command.feed_hold);
    EXPECT_LE(std::abs(o.command.override_pct - prev), max_step) << "cycle " << i;
    EXPECT_FALSE(o.record.adaptive);
    EXPECT_FALSE(o.record.learning);
    prev = o.command.override_pct;
  }
  EXPECT_EQ(o.command.override_pct, 100);
  EXPECT_EQ(cycle.counters().controller_steps.load(), steps);  // the controller did not step
}

TEST(ControlCycle, EnableAgainResumesFromTheOverrideInForceWithoutAStep) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);
  CycleOutput o = run_to_fmax(cycle, cut);
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kDisable, 0.0}));
  for (int i = 0; i < 1000; ++i) o = cut.step(cycle);
  ASSERT_EQ(o.command.override_pct, 100);
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kEnable, 0.0}));
  o = cut.step(cycle);
  EXPECT_TRUE(o.record.adaptive);
  EXPECT_LE(std::abs(o.command.override_pct - 100), 2);  // from 100 %, not from the old 150 %
  for (int i = 0; i < 1500; ++i) o = cut.step(cycle);
  EXPECT_EQ(o.command.override_pct, 150);  // controlling again
}

TEST(ControlCycle, ReferenceOutsideCutOnToOverloadIsRefusedAndAnAcceptedOneReachesTheController) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);
  EXPECT_FALSE(cycle.apply({OperatorRequestKind::kReference, c.supervisor.overload_force_n}));
  EXPECT_FALSE(cycle.apply({OperatorRequestKind::kReference, c.supervisor.cut_on_force_n}));
  EXPECT_FALSE(cycle.apply({OperatorRequestKind::kReference, std::nan("")}));
  EXPECT_EQ(cycle.reference_n(), c.controller.reference_n);
  CycleOutput o = run_to_fmax(cycle, cut);
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kReference, 250.0}));  // now 300 N is too much
  for (int i = 0; i < 3000; ++i) o = cut.step(cycle);
  EXPECT_EQ(o.record.reference_n, 250.0);
  EXPECT_EQ(o.command.override_pct, 40);  // the PI drives down to FMIN: the new reference acts
}

ToolSettings tool_like_config(const ControlCycleConfig& c) {
  return {c.controller.reference_n, c.supervisor.override_min_pct, c.supervisor.override_max_pct,
          c.conditioning.teeth};
}

TEST(ControlCycle, AToolsFmaxBelowTheConfigsCapsTheOverrideAndItsReferenceActs) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ScriptedCut cut(300.0);
  CycleOutput o = run_to_fmax(cycle, cut);  // 150 % (the config's FMAX)
  ToolSettings t = tool_like_config(c);
  t.override_max_pct = 120.0;
  t.reference_n = 700.0;
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kTool, 0.0, t}));
  int highest = 0;
  for (int i = 0; i < 2000; ++i) {
    o = cut.step(cycle);
    if (i > 5) highest = std::max(highest, o.command.override_pct);  // down at the fall slew first
  }
  EXPECT_EQ(highest, 120);
  EXPECT_EQ(o.command.override_pct, 120);
  EXPECT_EQ(o.record.reference_n, 700.0);
  EXPECT_DOUBLE_EQ(cycle.supervisor().override_max_pct(), 120.0);
  // The next tool has a FMIN above the config's: a reference below the force drives it there, not lower.
  t = tool_like_config(c);
  t.override_min_pct = 70.0;
  t.reference_n = 200.0;
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kTool, 0.0, t}));
  for (int i = 0; i < 3000; ++i) o = cut.step(cycle);
  EXPECT_EQ(o.command.override_pct, 70);
}

TEST(ControlCycle, AToolIsAppliedWholeOrNotAtAllAndNeverWidensTheConfiguredRange) {
  ControlCycleConfig c = lowpass_config();
  core::PiFeedController pi(core::PiFeedControllerConfig{});
  ControlCycle cycle(c, pi, nullptr);
  ToolSettings wider = tool_like_config(c);
  wider.reference_n = 500.0;
  wider.override_max_pct = c.supervisor.override_max_pct + 1.0;
  ToolSettings lower = tool_like_config(c);
  lower.reference_n = 500.0;
  lower.override_min_pct = c.supervisor.override_min_pct - 1.0;
  ToolSettings crossed = tool_like_config(c);
  crossed.reference_n = 500.0;
  crossed.override_min_pct = 120.0;
  crossed.override_max_pct = 110.0;
  ToolSettings no_teeth = tool_like_config(c);
  no_teeth.reference_n = 500.0;
  no_teeth.teeth = 0;
  ToolSettings bad_reference = tool_like_config(c);
  bad_reference.reference_n = c.supervisor.overload_force_n;
  bad_reference.teeth = 4;
  for (const ToolSettings& t : {wider, lower, crossed, no_teeth, bad_reference}) {
    EXPECT_FALSE(cycle.apply({OperatorRequestKind::kTool, 0.0, t}));
    EXPECT_EQ(cycle.reference_n(), c.controller.reference_n);
    EXPECT_EQ(cycle.teeth(), c.conditioning.teeth);
    EXPECT_DOUBLE_EQ(cycle.supervisor().override_min_pct(), c.supervisor.override_min_pct);
    EXPECT_DOUBLE_EQ(cycle.supervisor().override_max_pct(), c.supervisor.override_max_pct);
  }
}

// Cycles from a force drop until the tooth-peak force shows it: one tooth period.
int cycles_until_drop_shows(ControlCycle& cycle, ScriptedCut& cut) {
  cut.set_force(600.0);
  for (int i = 0; i < 200; ++i) (void)cut.step(cycle);
  cut.set_force(300.0);
  for (int i = 1; i <= 200; ++i) {
    if (cut.step(cycle).record.force_n < 301.0) return i;
  }
  return -1;
}

TEST(ControlCycle, AToolsTeethSetTheToothPeriodOfTheConditioning) {
  ControlCycleConfig c;  // tooth peak at 1200 rpm, 2 teeth: 25 ms
  c.supervisor.flatline_band_n = 0.0;
  core::ConstantFeedController constant(core::ConstantFeedControllerConfig{100.0});
  ControlCycle cycle(c, constant, nullptr);
  ScriptedCut cut(600.0);
  EXPECT_NEAR(cycles_until_drop_shows(cycle, cut), 25, 1);
  ToolSettings t = tool_like_config(c);
  t.teeth = 5;  // 10 ms
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kTool, 0.0, t}));
  EXPECT_EQ(cycle.teeth(), 5);
  EXPECT_NEAR(cycles_until_drop_shows(cycle, cut), 10, 1);
  t.teeth = 1;  // 50 ms: the window was sized for it
  ASSERT_TRUE(cycle.apply({OperatorRequestKind::kTool, 0.0, t}));
  EXPECT_NEAR(cycles_until_drop_shows(cycle, cut), 50, 1);
}

TEST(ControlCycle, RejectsAControllerPeriodShorterThanTheLoop) {
  ControlCycleConfig c;
  c.controller.period_us = 500;
  core::ConstantFeedController constant(core::ConstantFeedControllerConfig{100.0});
  EXPECT_THROW(ControlCycle(c, constant, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::control
