#include "sim/fanuc_cnc.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cncfnn::sim {
namespace {

constexpr double kDt = 0.0005;

FanucCncParams params() {
  FanucCncParams p;
  p.programmed_feed_mm_per_min = 600.0;  // 10 mm/s
  p.path_start_mm = 0.0;
  p.path_end_mm = 1000.0;
  return p;
}

TEST(FanucCnc, G012IsNegativeLogic) {
  EXPECT_EQ(FanucCnc::g012_from_percent(100), 155);
  EXPECT_EQ(FanucCnc::g012_from_percent(0), 255);
  EXPECT_EQ(FanucCnc::g012_from_percent(254), 1);
  EXPECT_EQ(FanucCnc::g012_from_percent(300), 1);
  EXPECT_EQ(FanucCnc::g012_from_percent(-5), 255);
  for (int p = 0; p <= 254; ++p) EXPECT_EQ(FanucCnc::percent_from_g012(FanucCnc::g012_from_percent(p)), p);
  EXPECT_EQ(FanucCnc::percent_from_g012(0), 0);  // 255 % is outside the range: read as stop
}

TEST(FanucCnc, OverrideIsTakenOnlyAtPmcScans) {
  FanucCnc cnc(params(), kDt);  // 8 ms scan = 16 steps
  cnc.step();                   // scan 1 at t = 0 latches 100 %
  EXPECT_EQ(cnc.applied_override_pct(), 100);
  for (int i = 0; i < 5; ++i) cnc.step();
  cnc.write_g012(FanucCnc::g012_from_percent(73));
  // Until the next scan (after 16 steps in total) the old value stays.
  while (cnc.pmc_scans() == 1) {
    EXPECT_EQ(cnc.applied_override_pct(), 100);
    cnc.step();
  }
  EXPECT_EQ(cnc.pmc_scans(), 2u);
  EXPECT_EQ(cnc.applied_override_pct(), 73);
  EXPECT_NEAR(cnc.t_s(), 0.008 + kDt, 1e-12);
}

TEST(FanucCnc, DriveHasDeadTimeThenFirstOrderLag) {
  FanucCncParams p = params();
  p.drive_accel_limit_mm_per_s2 = 1e9;  // isolate the lag
  FanucCnc cnc(p, kDt);
  const int dead_steps = static_cast<int>(p.drive_dead_time_s / kDt);
  for (int i = 0; i < dead_steps; ++i) {
    cnc.step();
    EXPECT_EQ(cnc.actual_feed_mm_per_min(), 0.0) << i;
  }
  cnc.step();
  EXPECT_GT(cnc.actual_feed_mm_per_min(), 0.0);
  // One time constant after the dead time: 63.2 % of 600 mm/min.
  for (int i = 1; i < static_cast<int>(p.drive_time_constant_s / kDt); ++i) cnc.step();
  EXPECT_NEAR(cnc.actual_feed_mm_per_min(), 600.0 * (1 - std::exp(-1.0)), 3.0);
}

TEST(FanucCnc, AccelerationIsLimited) {
  FanucCncParams p = params();
  p.drive_accel_limit_mm_per_s2 = 20.0;
  p.drive_dead_time_s = 0.0;
  FanucCnc cnc(p, kDt);
  double prev = 0.0;
  for (int i = 0; i < 400; ++i) {
    cnc.step();
    const double v = cnc.actual_feed_mm_per_min() / 60.0;
    ASSERT_LE(v - prev, 20.0 * kDt + 1e-12);
    prev = v;
  }
}

TEST(FanucCnc, FeedHoldStopsThePathAndReleaseResumes) {
  FanucCnc cnc(params(), kDt);
  for (int i = 0; i < 2000; ++i) cnc.step();
  EXPECT_NEAR(cnc.actual_feed_mm_per_min(), 600.0, 1.0);
  cnc.request_feed_hold(true);
  for (int i = 0; i < 4000; ++i) cnc.step();
  EXPECT_TRUE(cnc.feed_hold());
  EXPECT_TRUE(cnc.cycle_running());
  EXPECT_LT(cnc.actual_feed_mm_per_min(), 0.1);
  const double x = cnc.position_mm();
  for (int i = 0; i < 200; ++i) cnc.step();
  EXPECT_NEAR(cnc.position_mm(), x, 0.01);
  cnc.request_feed_hold(false);
  for (int i = 0; i < 4000; ++i) cnc.step();
  EXPECT_FALSE(cnc.feed_hold());
  EXPECT_NEAR(cnc.actual_feed_mm_per_min(), 600.0, 1.0);
}

TEST(FanucCnc, PathCompletionEndsTheCycleAndGivesTheMachiningTime) {
  FanucCncParams p = params();
  p.path_end_mm = 50.0;
  FanucCnc cnc(p, kDt);
  int steps = 0;
  while (cnc.cycle_running() && steps < 100000) {
    cnc.step();
    ++steps;
  }
  ASSERT_FALSE(cnc.cycle_running());
  // 50 mm at 10 mm/s, plus the drive delay (dead time + time constant).
  EXPECT_NEAR(cnc.machining_time_s(), 5.0 + p.drive_dead_time_s + p.drive_time_constant_s, 0.01);
  EXPECT_DOUBLE_EQ(cnc.position_mm(), 50.0);
  cnc.step();
  EXPECT_EQ(cnc.actual_feed_mm_per_min(), 0.0);
}

}  // namespace
}  // namespace cncfnn::sim
