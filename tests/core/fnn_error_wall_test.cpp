// The error wall (core/fnn_error_wall.hpp): the identity inside the band, a
// (1 + k) slope beyond it, continuous and odd; its slope against finite
// differences; what it does to the feed controller's response; the joint
// learning bound on 10^5 updates with it on; no allocation.
#include "core/fnn_error_wall.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

#include "core/fnn_feed_controller.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cncfnn::core {
namespace {

constexpr double kRef = 750.0;
constexpr double kWall = 0.03;  // 22.5 N at 750 N
constexpr double kGain = 8.0;

TEST(FnnErrorWall, IdentityInsideTheBand) {
  for (double e : {-22.5, -10.0, -1e-9, 0.0, 3.0, 22.5}) {
    EXPECT_EQ(error_behind_wall(e, kRef, kWall, kGain), e) << e;
  }
}

TEST(FnnErrorWall, SteeperBeyondTheBandAndOdd) {
  // 40 N: 22.5 + 9 x 17.5 = 180 N.
  EXPECT_NEAR(error_behind_wall(40.0, kRef, kWall, kGain), 22.5 + 9.0 * 17.5, 1e-12);
  EXPECT_NEAR(error_behind_wall(-40.0, kRef, kWall, kGain), -(22.5 + 9.0 * 17.5), 1e-12);
  // The band follows |reference|, not its sign.
  EXPECT_NEAR(error_behind_wall(40.0, -kRef, kWall, kGain), 22.5 + 9.0 * 17.5, 1e-12);
  for (double e = -300.0; e <= 300.0; e += 0.7) {
    EXPECT_DOUBLE_EQ(error_behind_wall(-e, kRef, kWall, kGain), -error_behind_wall(e, kRef, kWall, kGain));
  }
}

TEST(FnnErrorWall, ContinuousAndMonotoneAcrossTheBandEdge) {
  const double edge = kWall * kRef;
  for (double sign : {-1.0, 1.0}) {
    const double at = error_behind_wall(sign * edge, kRef, kWall, kGain);
    EXPECT_NEAR(error_behind_wall(sign * (edge + 1e-9), kRef, kWall, kGain), at, 1e-7);
    EXPECT_NEAR(error_behind_wall(sign * (edge - 1e-9), kRef, kWall, kGain), at, 1e-7);
  }
  double last = -std::numeric_limits<double>::infinity();
  for (double e = -200.0; e <= 200.0; e += 0.01) {
    const double w = error_behind_wall(e, kRef, kWall, kGain);
    EXPECT_GT(w, last);
    last = w;
  }
}

TEST(FnnErrorWall, SlopeMatchesFiniteDifferencesAwayFromTheEdge) {
  const double h = 1e-6;
  for (double e : {-300.0, -60.0, -23.0, -20.0, -5.0, 0.0, 5.0, 20.0, 23.0, 60.0, 300.0}) {
    const double fd =
        (error_behind_wall(e + h, kRef, kWall, kGain) - error_behind_wall(e - h, kRef, kWall, kGain)) / (2 * h);
    EXPECT_NEAR(error_wall_slope(e, kRef, kWall, kGain), fd, 1e-6) << e;
  }
}

TEST(FnnErrorWall, GainZeroOrNaNLeaveTheErrorAlone) {
  EXPECT_EQ(error_behind_wall(100.0, kRef, kWall, 0.0), 100.0);
  EXPECT_TRUE(std::isnan(error_behind_wall(std::numeric_limits<double>::quiet_NaN(), kRef, kWall, kGain)));
}

/// The first step of the fixed controller at force `force_n`, from 100 %
/// applied (ec = 0 on a first step, so e alone decides).
double override_change(const FnnFeedControllerConfig& c, double force_n) {
  FnnFeedController ctl(c);
  ctl.reset(100.0);
  FeedControlInput in;
  in.reference_n = kRef;
  in.applied_override_pct = 100.0;
  in.dt_s = c.period_s;
  in.force_n = force_n;
  in.learning_allowed = false;
  return ctl.step(in).override_pct - 100.0;
}

TEST(FnnErrorWall, ControllerReactsAsThePiInsideTheBandAndHarderBeyond) {
  FnnFeedControllerConfig walled;
  walled.learning = false;
  walled.error_wall_pct = 3.0;
  walled.error_wall_gain = 8.0;
  FnnFeedControllerConfig plain = walled;
  plain.error_wall_gain = 0.0;
  // 2 % above the reference: the same step.
  EXPECT_DOUBLE_EQ(override_change(walled, 1.02 * kRef), override_change(plain, 1.02 * kRef));
  // 10 % above: a decrease more than twice the plain one.
  const double w = override_change(walled, 1.10 * kRef);
  const double p = override_change(plain, 1.10 * kRef);
  EXPECT_LT(p, 0.0);
  EXPECT_LT(w, 2.0 * p);
}

TEST(FnnErrorWall, BadWallSettingsAreNamed) {
  FnnFeedControllerConfig c;
  c.error_wall_pct = -1.0;
  c.error_wall_gain = std::numeric_limits<double>::quiet_NaN();
  const auto p = c.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("error_wall_pct = -1: must be in [0, 100]"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("error_wall_gain = nan: must be in [0, 1000]"), std::string::npos) << p[1];
}

/// A plant of the paper's incremental gain (2.5 N/% at depth 1; 750 N at
/// 150 %: F = depth (g u + 375 N)) in the shape of the suite's loop:
/// 36 ms of dead time, a 100 ms lag, tooth-peak-like noise (AR(1), 1 % of the
/// reference), sampled every 8 ms. The shipped scaling (wall included) is
/// tuned for a loop like this one.
struct PaperLikePlant {
  double gain_n_per_pct = 2.5;
  double depth = 1.0;
  double force_n = 750.0;
  std::array<double, 4> pipe{100.0, 100.0, 100.0, 100.0};
  int head = 0;
  double noise_n = 0.0;
  std::mt19937 rng{11};
  std::normal_distribution<double> white{0.0, 1.0};
  double step(double override_pct) {
    const double delayed = pipe[static_cast<std::size_t>(head)];
    pipe[static_cast<std::size_t>(head)] = override_pct;
    head = (head + 1) % 4;
    force_n += 0.077 * (depth * (gain_n_per_pct * delayed + 375.0) - force_n);  // tau ~ 100 ms
    noise_n = 0.5 * noise_n + 0.866 * 0.01 * kRef * white(rng);
    return force_n + noise_n;
  }
};

TEST(FnnErrorWall, JointBoundHoldsOn1e5LearningUpdatesWithTheShippedWall) {
  const FnnFeedControllerConfig c;  // shipped defaults: the wall on
  ASSERT_GT(c.error_wall_gain, 0.0);
  FnnFeedController ctl(c);
  PaperLikePlant plant;
  double ov = 150.0;  // the force starts at the reference
  double max_b = 0.0, min_b = 1e300, err_sum = 0.0;
  std::int64_t ebp = 0;
  int err_n = 0;
  constexpr std::int64_t kSteps = 120000;
  for (std::int64_t k = 0; k < kSteps; ++k) {
    plant.depth = (k / 250) % 2 == 0 ? 1.0 : 1.15;  // +15 % force steps every 2 s: beyond the wall
    const double f = plant.step(ov);
    ov = std::clamp(ctl.step({f, kRef, ov, 0.008, true}).override_pct, 10.0, 250.0);
    const double b = ctl.last_learning_bound();
    if (b > 0.0) {
      ++ebp;
      max_b = std::max(max_b, b);
      min_b = std::min(min_b, b);
    }
    if (k % 250 > 125) {  // the second second of each depth
      err_sum += std::abs(f - kRef) / kRef;
      ++err_n;
    }
  }
  EXPECT_GE(ctl.learner().state().updates, 100000u);
  EXPECT_GT(ebp, 0);
  EXPECT_GT(min_b, 0.0);
  EXPECT_LE(max_b, c.learning_config.max_step_fraction + 1e-12);
  // And the loop holds the force: the mean |error| of the settled halves.
  const double mean_abs_error_pct = 100.0 * err_sum / err_n;
  std::printf("wall %.1f %% x%.1f: %lld EBP updates, B in [%.3g, %.3g], mean |error| settled %.2f %%\n",
              c.error_wall_pct, 1.0 + c.error_wall_gain, static_cast<long long>(ebp), min_b, max_b,
              mean_abs_error_pct);
  EXPECT_LT(mean_abs_error_pct, 3.0);
}

TEST(FnnErrorWall, WalledStepAllocatesNothing) {
  FnnFeedController ctl{FnnFeedControllerConfig{}};
  PaperLikePlant plant;
  double ov = 150.0;
  for (int k = 0; k < 500; ++k) ov = ctl.step({plant.step(ov), kRef, ov, 0.008, true}).override_pct;
  test::arm_allocation_counter();
  for (int k = 0; k < 20000; ++k) {
    plant.depth = (k / 250) % 2 == 0 ? 1.0 : 1.15;
    ov = std::clamp(ctl.step({plant.step(ov), kRef, ov, 0.008, true}).override_pct, 10.0, 250.0);
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
}

}  // namespace
}  // namespace cncfnn::core
