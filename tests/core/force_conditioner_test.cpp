#include "core/force_conditioner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace cncfnn::core {
namespace {

constexpr double kDt = 1.0 / 20000.0;

// Half-wave tooth pulses: r(t) = peak * max(0, sin(2 pi t / T)) on fy, fx = 0.
double pulse(double t, double period, double peak) {
  return peak * std::max(0.0, std::sin(2 * std::numbers::pi * t / period));
}

TEST(ForceConditioner, ToothPeriodFromSpindleSpeedAndTeeth) {
  EXPECT_DOUBLE_EQ(ForceConditioner::tooth_period_s(1200.0, 2), 0.025);
  EXPECT_DOUBLE_EQ(ForceConditioner::tooth_period_s(6000.0, 4), 0.0025);
}

TEST(ForceConditioner, ToothPeakIsTheMaximumOfTheResultantPerPeriod) {
  ForceConditioner c({ConditioningMode::kToothPeak, 0.025, 10.0});
  EXPECT_FALSE(c.ready());
  for (int i = 0; i < 500; ++i) c.add(0.6 * pulse(i * kDt, 0.025, 750.0), 0.8 * pulse(i * kDt, 0.025, 750.0), kDt);
  ASSERT_TRUE(c.ready());
  EXPECT_EQ(c.updates(), 1u);
  EXPECT_NEAR(c.force_n(), 750.0, 0.01);
}

TEST(ForceConditioner, ToothPeakUpdatesOncePerPeriodAndFollowsAStep) {
  ForceConditioner c({ConditioningMode::kToothPeak, 0.025, 10.0});
  for (int i = 0; i < 2000; ++i) c.add(0.0, pulse(i * kDt, 0.025, 500.0), kDt);  // 4 periods
  EXPECT_EQ(c.updates(), 4u);
  EXPECT_NEAR(c.force_n(), 500.0, 0.01);
  for (int i = 2000; i < 3000; ++i) c.add(0.0, pulse(i * kDt, 0.025, 800.0), kDt);
  EXPECT_EQ(c.updates(), 6u);
  EXPECT_NEAR(c.force_n(), 800.0, 0.01);
}

TEST(ForceConditioner, ToothMeanOfAHalfSineIsPeakOverPi) {
  ForceConditioner c({ConditioningMode::kToothMean, 0.025, 10.0});
  for (int i = 0; i < 500; ++i) c.add(pulse(i * kDt, 0.025, 750.0), 0.0, kDt);
  EXPECT_NEAR(c.force_n(), 750.0 / std::numbers::pi, 0.5);
}

TEST(ForceConditioner, WindowsStayAlignedWhenTheyAreNotAMultipleOfDt) {
  // 1/60 s windows at 20 kHz: 333.33 samples; after 60 windows exactly 1 s.
  ForceConditioner c({ConditioningMode::kToothMean, 1.0 / 60.0, 10.0});
  for (int i = 0; i < 20000; ++i) c.add(1.0, 0.0, kDt);
  EXPECT_EQ(c.updates(), 60u);
}

TEST(ForceConditioner, LowPassReachesSixtyThreePercentAfterOneTimeConstant) {
  ForceConditioner c({ConditioningMode::kLowPass, 0.025, 10.0});
  c.add(0.0, 0.0, kDt);
  const double tau = 1.0 / (2 * std::numbers::pi * 10.0);
  const int n = static_cast<int>(std::round(tau / kDt));
  for (int i = 0; i < n; ++i) c.add(0.0, 100.0, kDt);
  EXPECT_NEAR(c.force_n(), 100.0 * (1 - std::exp(-n * kDt / tau)), 1e-6);
  EXPECT_NEAR(c.force_n(), 63.2, 0.3);
}

TEST(ForceConditioner, NonFiniteSamplesAreSkippedAndCounted) {
  ForceConditioner c({ConditioningMode::kToothPeak, 0.025, 10.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 500; ++i) {
    if (i == 100) c.add(nan, 0.0, kDt);
    if (i == 200) c.add(0.0, inf, kDt);
    c.add(0.0, 300.0, kDt);
  }
  EXPECT_EQ(c.rejected_samples(), 2u);
  EXPECT_DOUBLE_EQ(c.force_n(), 300.0);
}

TEST(ForceConditioner, ResetForgetsTheValue) {
  ForceConditioner c({ConditioningMode::kToothPeak, 0.025, 10.0});
  for (int i = 0; i < 600; ++i) c.add(0.0, 300.0, kDt);
  c.reset();
  EXPECT_FALSE(c.ready());
  EXPECT_EQ(c.force_n(), 0.0);
}

TEST(ForceConditioner, RejectsNonPositivePeriod) {
  EXPECT_THROW(ForceConditioner({ConditioningMode::kToothPeak, 0.0, 10.0}), std::invalid_argument);
  EXPECT_THROW(ForceConditioner({ConditioningMode::kLowPass, 0.025, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
