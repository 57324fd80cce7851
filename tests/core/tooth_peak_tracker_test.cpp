#include "core/tooth_peak_tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace cncfnn::core {
namespace {

TEST(ToothPeakTracker, OnePeakPerToothPeriodOfTheResultant) {
  ToothPeakTracker t(0.025);  // 1200 rpm, 2 teeth
  const double dt = 1.0 / 20000.0;
  int teeth = 0;
  double last_peak = 0.0;
  for (int i = 0; i < 20000; ++i) {  // 1 s: 40 tooth periods
    const double time = i * dt;
    const double r = 800.0 * std::abs(std::sin(std::numbers::pi * time / 0.025));  // peaks of 800 N
    if (t.add(0.6 * r, 0.8 * r, dt)) {
      ++teeth;
      last_peak = t.peak_n();
    }
  }
  EXPECT_NEAR(teeth, 40, 1);
  EXPECT_NEAR(last_peak, 800.0, 1.0);
}

TEST(ToothPeakTracker, RestartDropsTheToothSpanningAGap) {
  ToothPeakTracker t(0.010);
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(t.add(900.0, 0.0, 0.001));  // half a tooth at 900 N
  t.restart();                                                          // a gap: that tooth is unknown
  bool done = false;
  for (int i = 0; i < 10 && !done; ++i) done = t.add(100.0, 0.0, 0.001);
  ASSERT_TRUE(done);  // one whole tooth after the restart, not half of one
  EXPECT_EQ(t.peak_n(), 100.0);  // the 900 N before the gap is not in it
}

TEST(ToothPeakTracker, SkipsNonFiniteSamples) {
  ToothPeakTracker t(0.001);
  (void)t.add(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0005);
  ASSERT_TRUE(t.add(30.0, 40.0, 0.0005));
  EXPECT_DOUBLE_EQ(t.peak_n(), 50.0);
}

}  // namespace
}  // namespace cncfnn::core
