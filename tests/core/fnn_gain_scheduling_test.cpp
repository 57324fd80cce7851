// Gain scheduling of the FNN feed controller from the online process
// identifier (output scaled by g0 / g_hat): the joint stability bound of every
// learning update at process gains 0.3x..3x, the scale it settles to, and no
// allocation in step().
#include "core/fnn_feed_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "tests/support/allocation_counter.hpp"

namespace cncfnn::core {
namespace {

constexpr double kReferenceGain = 7.5;  // N per % of the plant below at depth 1
constexpr double kReferenceN = 500.0;   // reachable inside [10, 250] % at 0.3x..3x and both depths

/// Force = gain x override x depth through a 3-step (24 ms) dead time and a
/// first-order lag (about 100 ms), sampled every 8 ms, plus tooth-peak-like
/// noise (AR(1), standard deviation 1 % of the reference). Fixed-size: no allocation per step.
struct NoisyLaggedPlant {
  double gain_n_per_pct = kReferenceGain;
  double depth = 1.0;
  double force_n = 0.0;
  std::array<double, 3> pipe{100.0, 100.0, 100.0};
  int head = 0;
  double noise_n = 0.0;
  std::mt19937 rng{7};
  std::normal_distribution<double> white{0.0, 1.0};
  double step(double override_pct) {
    const double delayed = pipe[static_cast<std::size_t>(head)];
    pipe[static_cast<std::size_t>(head)] = override_pct;
    head = (head + 1) % 3;
    force_n += 0.08 * (gain_n_per_pct * delayed * depth - force_n);
    noise_n = 0.5 * noise_n + 0.866 * 5.0 * white(rng);  // std 5 N = 1 % of the reference
    return force_n + noise_n;
  }
};

/// The scaling that suits this plant at the reference gain (its force responds
/// to every step undamped), with gain scheduling on and the identifier's
/// delay set to the plant's.
FnnFeedControllerConfig scheduled_config(GainSource source = GainSource::kIdentifier) {
  FnnFeedControllerConfig c;
  c.error_range_n = 300.0;
  c.error_rate_range_n_per_s = 20000.0;
  c.output_gain_pct = 0.5;
  c.gain_scheduling = true;
  c.gain_source = source;
  c.reference_gain_n_per_pct = kReferenceGain;
  c.secant_exponent = 1.0;  // this plant: F = g u depth, exactly proportional
  c.identifier.prior_gain_n_per_pct = kReferenceGain;
  c.identifier.delay_steps = 3;
  c.error_wall_gain = 0.0;  // tuned on the simulator's loop, like the ranges (fnn_feed_controller_test.cpp)
  return c;
}

struct ScheduledRun {
  std::uint64_t learner_updates = 0;
  std::int64_t ebp_updates = 0;  // updates with a joint bound B (EBP); SN is RLS
  double max_bound = 0.0;
  double min_bound = 1e300;
  double scale_min = 1e300;
  double scale_max = 0.0;
  double final_scale = 0.0;
  double final_abs_error_pct = 0.0;  // mean |F - ref| / ref over the last 2 s
  bool finite = true;
};

/// Closed loop at gain `ratio` x the reference for 10^5 + 50 steps, a learning
/// update on each step in the cut after the credit delay: depth steps 1.0 /
/// 1.25 every 1.5 s keep the override moving.
ScheduledRun run(double ratio, GainSource source) {
  constexpr std::int64_t kSteps = 100000 + 50;
  FnnFeedController ctl(scheduled_config(source));
  NoisyLaggedPlant plant;
  plant.gain_n_per_pct = kReferenceGain * ratio;
  ScheduledRun r;
  double ov = 100.0;
  double err_sum = 0.0;
  int err_n = 0;
  for (std::int64_t k = 0; k < kSteps; ++k) {
    plant.depth = (k / 188) % 2 == 0 ? 1.0 : 1.25;
    const double f = plant.step(ov);
    const FeedControlOutput out = ctl.step({f, kReferenceN, ov, 0.008, true});
    ov = std::clamp(out.override_pct, 10.0, 250.0);
    const double b = ctl.last_learning_bound();
    if (b > 0.0) {
      ++r.ebp_updates;
      r.max_bound = std::max(r.max_bound, b);
      r.min_bound = std::min(r.min_bound, b);
    }
    r.scale_min = std::min(r.scale_min, ctl.gain_scale());
    r.scale_max = std::max(r.scale_max, ctl.gain_scale());
    if (!std::isfinite(f) || !std::isfinite(ov)) r.finite = false;
    if (k >= kSteps - 250) {  // the last 2 s
      err_sum += std::abs(f - kReferenceN) / kReferenceN;
      ++err_n;
    }
  }
  r.learner_updates = ctl.learner().state().updates;
  r.final_scale = ctl.gain_scale();
  r.final_abs_error_pct = 100.0 * err_sum / std::max(err_n, 1);
  return r;
}

void expect_bound_holds(const ScheduledRun& r) {
  const double cap = FnnFeedControllerConfig{}.learning_config.max_step_fraction;
  EXPECT_TRUE(r.finite);
  EXPECT_GE(r.learner_updates, 100000u);
  EXPECT_GT(r.ebp_updates, 0);
  // The learner computes B on the network (its output before the scale), so
  // the bound of docs/zhou-fnn.md holds at every EBP update: 0 < B <= cap < 2.
  EXPECT_GT(r.min_bound, 0.0);
  EXPECT_LE(r.max_bound, cap + 1e-12);
  EXPECT_LT(r.max_bound, 2.0);
  const FnnFeedControllerConfig c;
  EXPECT_GE(r.scale_min, c.gain_scale_min);
  EXPECT_LE(r.scale_max, c.gain_scale_max);
}

TEST(FnnGainScheduling, StabilityBoundHoldsOn1e5LearningUpdatesAtProcessGains0_3xTo3x) {
  for (const GainSource source : {GainSource::kIdentifier, GainSource::kSecant}) {
    for (const double ratio : {0.3, 1.0, 3.0}) {
      SCOPED_TRACE(testing::Message() << "source " << static_cast<int>(source) << ", gain x" << ratio);
      const ScheduledRun r = run(ratio, source);
      expect_bound_holds(r);
      std::printf("source %d gain x%.1f: %llu updates (%lld EBP), B in [%.3g, %.3g], scale %.3f (x gain %.3f), "
                  "scale in [%.3f, %.3f], |error| last 2 s %.2f %%\n",
                  static_cast<int>(source), ratio, static_cast<unsigned long long>(r.learner_updates),
                  static_cast<long long>(r.ebp_updates), r.min_bound, r.max_bound, r.final_scale,
                  r.final_scale * ratio, r.scale_min, r.scale_max, r.final_abs_error_pct);
    }
  }
}

TEST(FnnGainScheduling, SecantScaleMakesTheLoopGainTheReferenceOneAndHoldsTheForce) {
  // F = g u depth: the secant gain ref / u is g x depth (depth 1 or 1.25), so
  // scale x g is within [0.8, 1] x g0 whatever g is.
  for (const double ratio : {0.3, 1.0, 3.0}) {
    SCOPED_TRACE(ratio);
    const ScheduledRun r = run(ratio, GainSource::kSecant);
    EXPECT_GT(r.final_scale * ratio, 0.75);
    EXPECT_LT(r.final_scale * ratio, 1.05);
    EXPECT_LT(r.final_abs_error_pct, 5.0);
  }
}

TEST(FnnGainScheduling, OffLeavesTheScaleAtOneAndTheIdentifierUnfed) {
  FnnFeedControllerConfig c = scheduled_config();
  c.gain_scheduling = false;
  FnnFeedController ctl(c);
  NoisyLaggedPlant plant;
  plant.gain_n_per_pct = 3.0 * kReferenceGain;
  double ov = 100.0;
  for (int k = 0; k < 5000; ++k) {
    plant.depth = (k / 188) % 2 == 0 ? 1.0 : 1.25;
    ov = std::clamp(ctl.step({plant.step(ov), kReferenceN, ov, 0.008, true}).override_pct, 10.0, 250.0);
  }
  EXPECT_EQ(ctl.gain_scale(), 1.0);
  EXPECT_EQ(ctl.identifier().samples_used(), 0u);
}

TEST(FnnGainScheduling, ScaleIsHeldWhileTheIdentifierIsNotValid) {
  // Air (learning not allowed) only: the identifier uses no sample, is never
  // valid, and the scale stays at 1 whatever the force says.
  FnnFeedController ctl(scheduled_config());
  double ov = 100.0;
  for (int k = 0; k < 2000; ++k) {
    ov = ctl.step({k % 2 == 0 ? 0.0 : 40.0, kReferenceN, ov, 0.008, false}).override_pct;
  }
  EXPECT_FALSE(ctl.identifier().valid());
  EXPECT_EQ(ctl.gain_scale(), 1.0);
}

TEST(FnnGainScheduling, ScheduledStepAllocatesNothing) {
  FnnFeedController ctl(scheduled_config());
  NoisyLaggedPlant plant;
  plant.gain_n_per_pct = 2.0 * kReferenceGain;
  double ov = 100.0;
  for (int k = 0; k < 500; ++k) ov = ctl.step({plant.step(ov), kReferenceN, ov, 0.008, true}).override_pct;
  test::arm_allocation_counter();
  for (int k = 0; k < 20000; ++k) {
    plant.depth = (k / 188) % 2 == 0 ? 1.0 : 1.25;
    ov = std::clamp(ctl.step({plant.step(ov), kReferenceN, ov, 0.008, true}).override_pct, 10.0, 250.0);
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
}

TEST(FnnGainScheduling, BadSchedulingSettingsAreNamed) {
  FnnFeedControllerConfig c;
  c.reference_gain_n_per_pct = 0.0;
  c.gain_scale_min = 2.0;
  c.gain_scale_rate_per_s = -1.0;
  c.error_rate_filter_s = -0.1;
  const auto p = c.problems();
  auto has = [&](const char* key) {
    return std::any_of(p.begin(), p.end(), [&](const std::string& s) { return s.rfind(key, 0) == 0; });
  };
  EXPECT_TRUE(has("reference_gain_n_per_pct = 0"));
  EXPECT_TRUE(has("gain_scale_min = 2"));
  EXPECT_TRUE(has("gain_scale_rate_per_s = -1"));
  EXPECT_TRUE(has("error_rate_filter_s = -0.1"));
}

}  // namespace
}  // namespace cncfnn::core
