#include "core/force_conditioner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

// Allocation counter for the real-time proof below.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cncfnn::core {
namespace {

constexpr double kDt = 1.0 / 20000.0;

// Half-wave tooth pulses: peak * max(0, sin(2 pi t / T)).
double pulse(double t, double period, double peak) {
  return peak * std::max(0.0, std::sin(2 * std::numbers::pi * t / period));
}

ForceConditionerConfig cfg(ConditioningMode mode, double period = 0.025, int capacity = 4096) {
  return {mode, period, 10.0, capacity};
}

TEST(ForceConditioner, ToothPeriodFromSpindleSpeedAndTeeth) {
  EXPECT_DOUBLE_EQ(ForceConditioner::tooth_period_s(1200.0, 2), 0.025);
  EXPECT_DOUBLE_EQ(ForceConditioner::tooth_period_s(6000.0, 4), 0.0025);
}

TEST(ForceConditioner, ToothPeakIsTheMaximumOfTheResultantOverOnePeriod) {
  ForceConditioner c(cfg(ConditioningMode::kToothPeak));
  for (int i = 0; i < 499; ++i) c.add(0.6 * pulse(i * kDt, 0.025, 750.0), 0.8 * pulse(i * kDt, 0.025, 750.0), kDt);
  EXPECT_FALSE(c.ready());
  c.add(0.0, 0.0, kDt);
  ASSERT_TRUE(c.ready());
  EXPECT_NEAR(c.force_n(), 750.0, 0.01);
}

TEST(ForceConditioner, ToothPeakShowsARiseAtOnceAndADropAfterOnePeriod) {
  ForceConditioner c(cfg(ConditioningMode::kToothPeak));
  for (int i = 0; i < 600; ++i) c.add(0.0, 500.0, kDt);
  c.add(0.0, 800.0, kDt);
  EXPECT_DOUBLE_EQ(c.force_n(), 800.0);
  for (int i = 0; i < 499; ++i) {
    c.add(0.0, 300.0, kDt);
    ASSERT_DOUBLE_EQ(c.force_n(), 800.0) << i;
  }
  c.add(0.0, 300.0, kDt);
  EXPECT_DOUBLE_EQ(c.force_n(), 300.0);
}

// Sliding values against a brute-force pass over the same samples (recursive vs batch).
void check_against_batch(ConditioningMode mode, double period, double dt) {
  ForceConditioner c(cfg(mode, period));
  std::vector<double> t, r;
  double now = 0.0;
  unsigned seed = 12345;
  for (int i = 0; i < 3000; ++i) {
    seed = seed * 1103515245u + 12345u;
    const double fx = static_cast<double>((seed >> 8) % 1000) - 500.0;
    seed = seed * 1103515245u + 12345u;
    const double fy = static_cast<double>((seed >> 8) % 1000);
    c.add(fx, fy, dt);
    now += dt;
    t.push_back(now);
    r.push_back(std::hypot(fx, fy));
    double best = 0.0, sum = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (t[k] > now - period * (1.0 - 1e-9)) {
        best = std::max(best, r[k]);
        sum += r[k];
        ++n;
      }
    }
    const double want = mode == ConditioningMode::kToothPeak ? best : sum / n;
    ASSERT_NEAR(c.force_n(), want, 1e-9 * std::max(1.0, want)) << "sample " << i;
  }
}

TEST(ForceConditioner, SlidingPeakEqualsBruteForceMaximum) { check_against_batch(ConditioningMode::kToothPeak, 0.025, kDt); }
TEST(ForceConditioner, SlidingMeanEqualsBruteForceMean) { check_against_batch(ConditioningMode::kToothMean, 0.025, kDt); }
TEST(ForceConditioner, WindowIsRightWhenThePeriodIsNotAMultipleOfDt) {
  check_against_batch(ConditioningMode::kToothPeak, 1.0 / 60.0, 1.0 / 7000.0);
  check_against_batch(ConditioningMode::kToothMean, 1.0 / 60.0, 1.0 / 7000.0);
}

TEST(ForceConditioner, UpdatesCountTeethAndLatchEachPeriodsPeak) {
  ForceConditioner c(cfg(ConditioningMode::kToothPeak));
  EXPECT_EQ(c.updates(), 0u);
  // Period k has peak 100 + 10 k.
  for (int k = 0; k < 6; ++k) {
    for (int i = 0; i < 500; ++i) {
      c.add(0.0, (i == 250 ? 100.0 + 10.0 * k : 50.0), kDt);
      if (i < 499) {
        ASSERT_EQ(c.updates(), static_cast<std::uint64_t>(k)) << k << " " << i;
      }
    }
    ASSERT_EQ(c.updates(), static_cast<std::uint64_t>(k + 1));
    EXPECT_DOUBLE_EQ(c.period_value_n(), 100.0 + 10.0 * k);
  }
  // Between boundaries the latched value holds while the sliding one moves.
  for (int i = 0; i < 300; ++i) c.add(0.0, 20.0, kDt);
  EXPECT_DOUBLE_EQ(c.period_value_n(), 150.0);
  EXPECT_DOUBLE_EQ(c.force_n(), 50.0);
  c.reset();
  EXPECT_EQ(c.updates(), 0u);
}

TEST(ForceConditioner, ToothMeanOfAHalfSineIsPeakOverPi) {
  ForceConditioner c(cfg(ConditioningMode::kToothMean));
  for (int i = 0; i < 500; ++i) c.add(pulse(i * kDt, 0.025, 750.0), 0.0, kDt);
  EXPECT_NEAR(c.force_n(), 750.0 / std::numbers::pi, 0.5);
}

TEST(ForceConditioner, FullWindowDropsTheOldestAndCountsThem) {
  ForceConditioner c(cfg(ConditioningMode::kToothMean, 0.025, 100));
  for (int i = 0; i < 400; ++i) c.add(0.0, 1.0, kDt);
  for (int i = 0; i < 100; ++i) c.add(0.0, 3.0, kDt);
  EXPECT_DOUBLE_EQ(c.force_n(), 3.0);  // only the newest 100 samples remain
  EXPECT_EQ(c.overflowed_samples(), 400u);
}

TEST(ForceConditioner, LowPassReachesSixtyThreePercentAfterOneTimeConstant) {
  ForceConditioner c(cfg(ConditioningMode::kLowPass));
  c.add(0.0, 0.0, kDt);
  const double tau = 1.0 / (2 * std::numbers::pi * 10.0);
  const int n = static_cast<int>(std::round(tau / kDt));
  for (int i = 0; i < n; ++i) c.add(0.0, 100.0, kDt);
  EXPECT_NEAR(c.force_n(), 100.0 * (1 - std::exp(-n * kDt / tau)), 1e-6);
  EXPECT_NEAR(c.force_n(), 63.2, 0.3);
}

TEST(ForceConditioner, NonFiniteSamplesAreSkippedAndCounted) {
  ForceConditioner c(cfg(ConditioningMode::kToothPeak));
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

TEST(ForceConditioner, ResetForgetsTheWindow) {
  ForceConditioner c(cfg(ConditioningMode::kToothPeak));
  for (int i = 0; i < 600; ++i) c.add(0.0, 300.0, kDt);
  c.reset();
  EXPECT_FALSE(c.ready());
  EXPECT_EQ(c.force_n(), 0.0);
  c.add(0.0, 10.0, kDt);
  EXPECT_DOUBLE_EQ(c.force_n(), 10.0);
}

TEST(ForceConditioner, AddAllocatesNothing) {
  for (auto mode : {ConditioningMode::kToothPeak, ConditioningMode::kToothMean, ConditioningMode::kLowPass}) {
    ForceConditioner c(cfg(mode, 0.025, 600));
    const long before = g_allocations.load();
    for (int i = 0; i < 100000; ++i) c.add(pulse(i * kDt, 0.025, 700.0), 0.5 * pulse(i * kDt, 0.025, 700.0), kDt);
    c.reset();
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(ForceConditioner, RejectsInvalidConfig) {
  EXPECT_THROW(ForceConditioner(cfg(ConditioningMode::kToothPeak, 0.0)), std::invalid_argument);
  EXPECT_THROW(ForceConditioner({ConditioningMode::kLowPass, 0.025, 0.0, 16}), std::invalid_argument);
  EXPECT_THROW(ForceConditioner(cfg(ConditioningMode::kToothPeak, 0.025, 0)), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
