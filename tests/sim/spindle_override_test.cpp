// Spindle-speed override (G030) of the simulated FANUC and what the machine
// makes of the spindle speed: feed per tooth, force, torque and power.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/fanuc_cnc.hpp"
#include "sim/machine_model.hpp"

namespace cncfnn::sim {
namespace {

constexpr double kDt = 0.0005;

FanucCncParams cnc_params() {
  FanucCncParams p;
  p.programmed_feed_mm_per_min = 600.0;
  p.path_start_mm = 0.0;
  p.path_end_mm = 1000.0;
  p.spindle.programmed_rpm = 2000.0;
  return p;
}

TEST(SpindleOverride, G030IsPositiveLogicInOnePercentStepsClampedTo254) {
  for (int p = 0; p <= 254; ++p) {
    EXPECT_EQ(FanucCnc::g030_from_percent(p), p);
    EXPECT_EQ(FanucCnc::percent_from_g030(FanucCnc::g030_from_percent(p)), p);
  }
  EXPECT_EQ(FanucCnc::g030_from_percent(-3), 0);
  EXPECT_EQ(FanucCnc::g030_from_percent(300), 254);
  EXPECT_EQ(FanucCnc::percent_from_g030(255), 254);
}

TEST(SpindleOverride, TakenOnlyAtPmcScansAndTheDriveFollowsWithLagAndAccelLimit) {
  FanucCncParams p = cnc_params();
  FanucCnc cnc(p, kDt);  // 8 ms scan = 16 steps
  cnc.step();            // scan 1
  EXPECT_EQ(cnc.applied_spindle_override_pct(), 100);
  EXPECT_EQ(cnc.spindle_rpm(), 2000.0);
  for (int i = 0; i < 5; ++i) cnc.step();
  cnc.write_g030(FanucCnc::g030_from_percent(150));
  while (cnc.pmc_scans() == 1) {
    EXPECT_EQ(cnc.applied_spindle_override_pct(), 100);
    EXPECT_EQ(cnc.spindle_rpm(), 2000.0);  // nothing moves before the latch
    cnc.step();
  }
  EXPECT_EQ(cnc.applied_spindle_override_pct(), 150);
  EXPECT_DOUBLE_EQ(cnc.commanded_spindle_rpm(), 3000.0);
  // +1000 rpm through a 0.25 s lag: the lag's initial slope (4000 rpm/s) is
  // above the 1500 rpm/s limit, so the speed first rises on the limit.
  const double rpm0 = cnc.spindle_rpm();
  for (int i = 0; i < 100; ++i) cnc.step();  // 50 ms
  EXPECT_NEAR(cnc.spindle_rpm() - rpm0, 1500.0 * 0.05, 1.0);
  for (int i = 0; i < 6000; ++i) cnc.step();  // 3 s: settled
  EXPECT_NEAR(cnc.spindle_rpm(), 3000.0, 1.0);
}

TEST(SpindleOverride, AFractionalRequestIsHeldToWholePercent) {
  // The register holds whole percent: what the controller computes is rounded
  // before the write (the supervisor does it), 1 % = 20 rpm at S2000.
  FanucCnc cnc(cnc_params(), kDt);
  cnc.write_g030(FanucCnc::g030_from_percent(static_cast<int>(std::lround(87.4))));
  for (int i = 0; i < 8000; ++i) cnc.step();
  EXPECT_EQ(cnc.applied_spindle_override_pct(), 87);
  EXPECT_NEAR(cnc.spindle_rpm(), 1740.0, 1e-3);  // 87 %, not 87.4 % (1748 rpm)
}

TEST(SpindleOverride, AtOneHundredPercentTheSpindleTurnsAtExactlyTheProgrammedSpeed) {
  // The condition for the existing scenarios to run bit-identically.
  FanucCncParams p = cnc_params();
  p.spindle.programmed_rpm = 1237.3;
  FanucCnc cnc(p, kDt);
  for (int i = 0; i < 20000; ++i) {
    cnc.step();
    ASSERT_EQ(cnc.spindle_rpm(), 1237.3) << i;
  }
}

MachineConfig flat_slot(double kte) {
  MachineConfig c;
  c.tool = {ToolType::kFlatEnd, 16.0, 4, 0.0};  // straight flutes: closed-form mean torque
  c.material = {"test", 2000, 700, 0, kte, 0, 0, "test"};
  c.axial_disks = 8;
  c.spindle_rpm = 1500.0;
  c.geometry = CutGeometry({{-50.0, 500.0, 4.0, 4.0, 16.0}});
  c.cnc.path_start_mm = 0.0;
  c.cnc.path_end_mm = 490.0;
  c.cnc.programmed_feed_mm_per_min = 600.0;
  c.adc.scan_rate_hz = 10000.0;
  c.amplifier.noise_n_rms = 0.0;
  return c;
}

struct RevolutionMeans {
  double fx_n = 0.0;
  double fy_n = 0.0;
  double torque_n_m = 0.0;
  double power_w = 0.0;
  double rpm = 0.0;
  double feed_per_tooth_mm = 0.0;
};

// Mean ground truth over `revolutions` full turns at the current speed.
RevolutionMeans means_over(MachineModel& m, int revolutions) {
  RevolutionMeans r;
  const double rpm = m.cnc().spindle_rpm();
  const auto scans = static_cast<int>(std::lround(revolutions * 60.0 / rpm * m.config().adc.scan_rate_hz));
  for (int i = 0; i < scans; ++i) {
    m.advance(m.scan_period_ns());
    const MachineTruth& t = m.truth();
    r.fx_n += t.force.fx_n / scans;
    r.fy_n += t.force.fy_n / scans;
    r.torque_n_m += t.force.torque_n_m / scans;
    r.power_w += t.spindle_power_w / scans;
    r.rpm += t.spindle_rpm / scans;
    r.feed_per_tooth_mm += t.feed_per_tooth_mm / scans;
  }
  return r;
}

TEST(SpindleOverride, FeedPerToothFollowsTheActualSpindleSpeedAndForceScalesWithIt) {
  // No edge forces: mean forces are proportional to c = f / (Z n), so halving
  // n at the same feed doubles them.
  MachineModel m(flat_slot(0.0), 3);
  for (int i = 0; i < 3000; ++i) m.advance(1'000'000);  // 3 s: feed settled, in the cut
  const RevolutionMeans full = means_over(m, 20);
  m.cnc().write_g030(FanucCnc::g030_from_percent(50));
  for (int i = 0; i < 3000; ++i) m.advance(1'000'000);
  const RevolutionMeans half = means_over(m, 20);
  EXPECT_NEAR(full.rpm, 1500.0, 1e-9);
  EXPECT_NEAR(half.rpm, 750.0, 1e-3);
  EXPECT_NEAR(full.feed_per_tooth_mm, 600.0 / (4 * 1500.0), 1e-9);
  EXPECT_NEAR(half.feed_per_tooth_mm, 600.0 / (4 * 750.0), 1e-6);
  EXPECT_NEAR(half.fx_n / full.fx_n, 2.0, 0.01);
  EXPECT_NEAR(half.fy_n / full.fy_n, 2.0, 0.01);
  EXPECT_NEAR(half.torque_n_m / full.torque_n_m, 2.0, 0.01);
  // Power = T omega: the torque doubled, omega halved, so the cutting power
  // (Ktc times the metal removal rate, the same feed) stays.
  EXPECT_NEAR(half.power_w / full.power_w, 1.0, 0.01);
}

TEST(SpindleOverride, PowerIsTorqueTimesOmegaAndEqualsKtcTimesRemovalRatePlusEdgePower) {
  const double kte = 40.0;
  MachineConfig c = flat_slot(kte);
  MachineModel m(c, 3);
  m.cnc().write_g030(FanucCnc::g030_from_percent(120));
  for (int i = 0; i < 3000; ++i) m.advance(1'000'000);
  for (int i = 0; i < 200; ++i) {
    m.advance(m.scan_period_ns());
    const MachineTruth& t = m.truth();
    ASSERT_DOUBLE_EQ(t.spindle_power_w, t.force.torque_n_m * 2.0 * std::numbers::pi * t.spindle_rpm / 60.0);
  }
  const RevolutionMeans r = means_over(m, 20);
  ASSERT_NEAR(r.rpm, 1800.0, 1e-3);
  // Slot, straight flutes, Z teeth: mean torque = R a Z / (2 pi) (2 Ktc c + pi Kte).
  const double radius_mm = 8.0, depth_mm = 4.0, z = 4.0;
  const double feed_mm_per_s = 600.0 / 60.0;
  const double c_mm = feed_mm_per_s / (z * r.rpm / 60.0);
  const double torque = radius_mm * depth_mm * z / (2.0 * std::numbers::pi) *
                        (2.0 * 2000.0 * c_mm + std::numbers::pi * kte) * 1e-3;
  EXPECT_NEAR(r.torque_n_m, torque, 0.01 * torque);
  // The same as an energy balance: Ktc x removal rate + Kte x edge length x speed.
  const double removal_mm3_per_s = depth_mm * 2.0 * radius_mm * feed_mm_per_s;
  const double omega = 2.0 * std::numbers::pi * r.rpm / 60.0;
  const double edge_w = kte * depth_mm * z / 2.0 * radius_mm * omega * 1e-3;
  EXPECT_NEAR(r.power_w, 2000.0 * removal_mm3_per_s * 1e-3 + edge_w, 0.01 * r.power_w);
}

TEST(SpindleOverride, LoadMeterLagsTheTruePowerAddsTheStatedNoiseAndLeavesTheForceStreamAlone) {
  MachineConfig c = flat_slot(40.0);
  c.load_meter.noise_w_rms = 0.0;
  c.load_meter.time_constant_s = 0.1;
  MachineModel quiet(c, 5);
  c.load_meter.noise_w_rms = 25.0;
  MachineModel noisy(c, 5);
  double sum2 = 0.0;
  int n = 0;
  for (int i = 0; i < 3000; ++i) {
    quiet.advance(1'000'000);
    noisy.advance(1'000'000);
    ASSERT_EQ(quiet.ad_words().size(), noisy.ad_words().size());
    for (std::size_t k = 0; k < quiet.ad_words().size(); ++k) ASSERT_EQ(quiet.ad_words()[k], noisy.ad_words()[k]);
    const double d = noisy.measured_spindle_power_w() - quiet.measured_spindle_power_w();
    sum2 += d * d;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 25.0, 1.5);
  // Settled in the cut: the meter reads the mean power (the tooth ripple is filtered out).
  const RevolutionMeans r = means_over(quiet, 20);
  EXPECT_NEAR(quiet.measured_spindle_power_w(), r.power_w, 0.02 * r.power_w);
  // First-order lag: one time constant after a step of the true power, 63 %.
  SpindleLoadMeter meter({0.1, 0.0}, 1e-4, 1);
  for (int i = 0; i < 1000; ++i) meter.step(1000.0);
  EXPECT_NEAR(meter.reading_w(), 1000.0 * (1.0 - std::exp(-1.0)), 0.5);
}

}  // namespace
}  // namespace cncfnn::sim
