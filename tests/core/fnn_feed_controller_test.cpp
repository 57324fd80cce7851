// The feed controller's sign convention and closed-loop behaviour on a simple
// lagged plant (the realistic milling loop is tested in tests/sim/).
#include "core/fnn_feed_controller.hpp"

#include "core/fnn_model_text.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

namespace cncfnn::core {
namespace {

/// Force = gain x override x depth, through a dead time and a first-order lag,
/// sampled every 8 ms: the shape of the milling loop without its ripple.
struct LaggedPlant {
  double gain_n_per_pct = 7.5;
  double depth = 1.0;
  double force_n = 0.0;
  std::deque<double> pipe = std::deque<double>(3, 100.0);  // 24 ms dead time
  double step(double override_pct) {
    pipe.push_back(override_pct);
    const double delayed = pipe.front();
    pipe.pop_front();
    force_n += 0.08 * (gain_n_per_pct * delayed * depth - force_n);  // tau ~ 100 ms
    return force_n;
  }
};

struct LoopResult {
  double final_force_n;
  double peak_after_step_n;
  double final_override_pct;
};

/// The scaling that suits LaggedPlant (its force responds to every 8 ms step
/// undamped; the milling loop's defaults are tuned on the simulator instead).
FnnFeedControllerConfig lagged_plant_config() {
  FnnFeedControllerConfig c;
  c.error_range_n = 300.0;
  c.error_rate_range_n_per_s = 20000.0;
  c.output_gain_pct = 0.5;
  // The error wall is tuned on the simulator's loop, like the ranges above;
  // on this undamped plant it limit-cycles (ErrorWallNeedsTheLoopsMargin).
  c.error_wall_gain = 0.0;
  return c;
}

LoopResult run_loop(FnnFeedController& ctl, double sign) {
  LaggedPlant plant;
  double ov = 100.0, peak = 0.0;
  for (int k = 0; k < 3000; ++k) {
    plant.depth = k < 1500 ? 1.0 : 1.6;  // axial depth step
    const double f = plant.step(ov);
    if (k >= 1500) peak = std::max(peak, f);
    // sign = -1 feeds the controller e = F_r - F_m (eq. 56 as printed).
    const double seen = sign > 0 ? f : 2 * 750.0 - f;
    FeedControlInput in{seen, 750.0, ov, 0.008, true};
    ov = std::clamp(ctl.step(in).override_pct, 0.0, 200.0);
  }
  return {plant.force_n, peak, ov};
}

TEST(FnnFeedController, ForceAboveTheReferenceLowersTheOverride) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  FeedControlInput in{900.0, 750.0, 100.0, 0.008, false};
  EXPECT_LT(ctl.step(in).override_pct, 100.0);
  ctl.reset(100.0);
  in.force_n = 600.0;
  EXPECT_GT(ctl.step(in).override_pct, 100.0);
}

TEST(FnnFeedController, ClosedLoopHoldsTheReferenceThroughADepthStep) {
  for (bool learning : {false, true}) {
    FnnFeedControllerConfig c = lagged_plant_config();
    c.learning = learning;
    FnnFeedController ctl(c);
    const LoopResult r = run_loop(ctl, +1.0);
    EXPECT_NEAR(r.final_force_n, 750.0, 0.05 * 750.0) << ctl.name();
    EXPECT_NEAR(r.final_override_pct, 100.0 / 1.6, 5.0) << ctl.name();
    EXPECT_LT(r.peak_after_step_n, 1.6 * 750.0) << ctl.name();
  }
}

TEST(FnnFeedController, ErrorWallNeedsTheLoopsMargin) {
  // The wall multiplies the integral action beyond its band by 1 + gain. This
  // plant answers every 8 ms step undamped, and with its scaling the fixed
  // loop has no margin for that: the shipped wall (4 at 3 %) leaves the
  // force off the reference (docs/adaptation.md, "The error wall", limits).
  FnnFeedControllerConfig c = lagged_plant_config();
  c.learning = false;
  c.error_wall_gain = FnnFeedControllerConfig{}.error_wall_gain;
  c.error_wall_pct = FnnFeedControllerConfig{}.error_wall_pct;
  FnnFeedController ctl(c);
  const LoopResult r = run_loop(ctl, 1.0);
  EXPECT_GT(std::abs(r.final_force_n - 750.0), 0.05 * 750.0) << r.final_force_n;
}

TEST(FnnFeedController, PapersEquation56SignWithTable1IsPositiveFeedback) {
  FnnFeedControllerConfig c = lagged_plant_config();
  c.learning = false;
  FnnFeedController ctl(c);
  const LoopResult r = run_loop(ctl, -1.0);
  // The override runs to a limit and the force leaves the reference.
  EXPECT_TRUE(r.final_override_pct <= 0.5 || r.final_override_pct >= 199.5) << r.final_override_pct;
  EXPECT_GT(std::abs(r.final_force_n - 750.0), 300.0);
}

/// Eight simulated minutes of depth steps between 0.6 and 1.8 of nominal; returns
/// the worst deviation of the force from the reference over the settled second
/// half of each 12 s segment.
double worst_settled_error_over_long_run(const FnnFeedControllerConfig& c) {
  FnnFeedController ctl(c);
  LaggedPlant plant;
  double ov = 100.0, worst = 0.0;
  const int segment = 1500;
  for (int k = 0; k < 60000; ++k) {
    plant.depth = 0.6 + 0.15 * ((k / segment * 7919) % 9);
    const double f = plant.step(ov);
    if (k % segment > segment / 2) worst = std::max(worst, std::abs(f - 750.0));
    FeedControlInput in{f, 750.0, ov, 0.008, true};
    ov = std::clamp(ctl.step(in).override_pct, 0.0, 254.0);
  }
  return worst;
}

TEST(FnnFeedController, OnlineLearningStaysStableOverALongRunOfDepthSteps) {
  FnnFeedControllerConfig c = lagged_plant_config();
  EXPECT_LT(worst_settled_error_over_long_run(c), 0.05 * 750.0);
}

TEST(FnnFeedController, WithoutTrustRegionsTheRuleTableWindsUpOverALongRun) {
  // The failure the trust regions exist for (docs/zhou-fnn.md).
  FnnFeedControllerConfig c = lagged_plant_config();
  c.learning_config.consequent_trust_region = 1e9;
  c.learning_config.centre_trust_region = 1e9;
  c.learning_config.width_ratio_min = 0.0;
  c.learning_config.width_ratio_max = 1e9;
  EXPECT_GT(worst_settled_error_over_long_run(c), 0.2 * 750.0);
}

TEST(FnnFeedController, StepsBelowTheCncResolutionAccumulateInsteadOfBeingRoundedAway) {
  FnnFeedControllerConfig c;
  c.learning = false;
  FnnFeedController ctl(c);
  ctl.reset(100.0);
  // A small steady error asks for well under 1 % per step; the CNC applies whole percent.
  double applied = 100.0, command = 100.0;
  for (int k = 0; k < 200; ++k) {
    FeedControlInput in{760.0, 750.0, applied, 0.008, false};
    command = ctl.step(in).override_pct;
    applied = std::round(command);
  }
  EXPECT_LT(applied, 99.0);  // rounding the applied value each step would leave it at 100
}

TEST(FnnFeedController, FollowsTheAppliedOverrideWhenTheCncDoesNotFollowTheCommand) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  ctl.reset(100.0);
  FeedControlInput in{750.0, 750.0, 40.0, 0.008, false};  // supervisor clamped to 40 %
  EXPECT_NEAR(ctl.step(in).override_pct, 40.0, 1.0);
}

TEST(FnnFeedController, NonFiniteForceHoldsTheAppliedOverride) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  FeedControlInput in{std::numeric_limits<double>::quiet_NaN(), 750.0, 83.0, 0.008, true};
  const FeedControlOutput out = ctl.step(in);
  EXPECT_DOUBLE_EQ(out.override_pct, 83.0);
  EXPECT_TRUE(out.flags & kControllerFlagBadInput);
  EXPECT_EQ(out.phase, LearningPhase::kFrozen);
}

TEST(FnnFeedController, LearningFrozenWhenNotAllowed) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  const FnnParams before = ctl.network().params();
  FeedControlInput in{900.0, 750.0, 100.0, 0.008, false};
  for (int k = 0; k < 100; ++k) EXPECT_EQ(ctl.step(in).phase, LearningPhase::kFrozen);
  EXPECT_EQ(ctl.network().params().centre, before.centre);
  EXPECT_EQ(ctl.network().params().we, before.we);
}

// At entry the override sits at the supervisor's ceiling while the force is
// still low: those steps say nothing about what the rules should have asked.
TEST(FnnFeedController, LearnsOnlyFromStepsTheCncCarriedOut) {
  const auto run = [](bool clamped) {
    FnnFeedController ctl(FnnFeedControllerConfig{});
    ctl.reset(100.0);
    double applied = 100.0;
    for (int k = 0; k < 200; ++k) {
      FeedControlInput in{500.0, 750.0, applied, 0.008, true};  // force low: asks for more feed
      const double command = ctl.step(in).override_pct;
      applied = clamped ? 100.0 : command;  // the supervisor holds 100 %, or the CNC follows
    }
    return ctl.network().params();
  };
  const FnnFeedControllerConfig defaults;
  const FnnParams initial = defaults.default_model().params;
  const FnnParams followed = run(false);
  const FnnParams held = run(true);
  const double moved = (followed.centre - initial.centre).cwiseAbs().maxCoeff() +
                       (followed.sigma - initial.sigma).cwiseAbs().maxCoeff();
  EXPECT_GT(moved, 1e-3) << "learns (EBP on centres and widths) when the CNC follows";
  EXPECT_EQ(held.centre, initial.centre) << "no credit for commands the CNC did not carry out";
  EXPECT_EQ(held.sigma, initial.sigma);
  EXPECT_EQ(held.we, initial.we);
}

TEST(FnnFeedController, RestoreCheckpointReturnsToTheLastGoodModel) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  ctl.checkpoint();
  const FnnParams good = ctl.network().params();
  for (int k = 0; k < 200; ++k) {
    FeedControlInput in{750.0 + 200.0 * std::sin(0.1 * k), 750.0, 100.0, 0.008, true};
    (void)ctl.step(in);
  }
  EXPECT_NE(ctl.network().params().centre, good.centre);
  ctl.restore_checkpoint();
  EXPECT_EQ(ctl.network().params().centre, good.centre);
  EXPECT_EQ(ctl.network().params().we, good.we);
  EXPECT_EQ(ctl.learner().state().phase, LearningPhase::kEbp);
}

/// The FNN5 configurations: every input FNN5, and Gaussian e with FNN5 ec.
std::vector<FnnFeedControllerConfig> fnn5_configs() {
  FnnFeedControllerConfig all;
  all.membership = MembershipKind::kFnn5;
  FnnFeedControllerConfig mixed;
  mixed.membership = InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5});
  return {all, mixed};
}

/// The daemon-config test's loop: a first-order force with a 30 % load step
/// every 500 steps, so EBP keeps moving w23 and the anchors.
struct StepLoad {
  double force_n = 0.0;
  double override_pct = 100.0;
  int k = 0;
  void run(FnnFeedController& ctl, int steps) {
    for (int end = k + steps; k < end; ++k) {
      force_n += 0.3 * (7.5 * override_pct * (k % 1000 < 500 ? 1.0 : 1.3) - force_n);
      override_pct = ctl.step({force_n, 750.0, override_pct, 0.008, true}).override_pct;
    }
  }
};

/// Largest |a - b| of the two networks' outputs on a grid over the universe
/// (and a little beyond: the shoulders).
double largest_output_difference(FnnNetwork a, FnnNetwork b) {
  double worst = 0.0;
  for (double e = -6.5; e <= 6.5; e += 0.125) {
    for (double ec = -6.5; ec <= 6.5; ec += 0.125) {
      const Eigen::Vector2d x(e, ec);
      worst = std::max(worst, std::abs(a.forward(x)(0) - b.forward(x)(0)));
    }
  }
  return worst;
}

TEST(FnnFeedController, RestoreCheckpointGivesBackTheCheckpointedFnn5NetworkBitForBit) {
  for (const FnnFeedControllerConfig& c : fnn5_configs()) {
    SCOPED_TRACE(membership_list(c.default_model().shape));
    FnnFeedController ctl(c);
    StepLoad loop;
    loop.run(ctl, 700);
    ctl.checkpoint();
    const FnnNetwork good = ctl.network();
    loop.run(ctl, 700);
    ASSERT_NE(ctl.network().params().w23, good.params().w23) << "w23 did not learn";
    ASSERT_NE(ctl.network().params().fnn5_anchor, good.params().fnn5_anchor) << "no anchor moved";
    ASSERT_GT(largest_output_difference(ctl.network(), good), 0.0);
    ctl.restore_checkpoint();
    EXPECT_EQ(ctl.network().params().w23, good.params().w23);
    EXPECT_EQ(ctl.network().params().fnn5_anchor, good.params().fnn5_anchor);
    EXPECT_EQ(ctl.network().params().centre, good.params().centre);
    EXPECT_EQ(ctl.network().params().sigma, good.params().sigma);
    EXPECT_EQ(ctl.network().params().we, good.params().we);
    EXPECT_EQ(largest_output_difference(ctl.network(), good), 0.0);
  }
}

// A restart must not change an FNN5 controller: the model text carries the
// eq. (22) anchors and the refresh round robin, so the reloaded controller is
// the running one and, fed the same forces, keeps learning the same way.
TEST(FnnFeedController, Fnn5ControllerSavedAndReloadedIsTheRunningOneAndLearnsOnIdentically) {
  for (const FnnFeedControllerConfig& c : fnn5_configs()) {
    SCOPED_TRACE(membership_list(c.default_model().shape));
    FnnFeedController a(c);
    StepLoad loop_a;
    loop_a.run(a, 1500);
    const FnnModel saved = a.model();
    ASSERT_GT(saved.learner.updates, 0u);
    FnnFeedController b(c);
    b.load_model(model_from_text(model_to_text(saved), "model.txt"));
    EXPECT_EQ(b.network().params().fnn5_anchor, a.network().params().fnn5_anchor);
    EXPECT_EQ(b.learner().state().fnn5_next_term, a.learner().state().fnn5_next_term);
    EXPECT_EQ(largest_output_difference(a.network(), b.network()), 0.0);
    // Both go on from the same loop state (a restart empties the credit history).
    a.reset(loop_a.override_pct);
    b.reset(loop_a.override_pct);
    StepLoad loop_b = loop_a;
    int first_difference = -1;
    for (int k = 0; k < 1500 && first_difference < 0; ++k) {
      loop_a.run(a, 1);
      loop_b.run(b, 1);
      if (loop_a.override_pct != loop_b.override_pct) first_difference = k;
    }
    EXPECT_EQ(first_difference, -1) << "the reloaded controller's override differs from step " << first_difference;
    EXPECT_GT(a.learner().state().updates, saved.learner.updates) << "did not learn after the reload";
    EXPECT_EQ(b.network().params().w23, a.network().params().w23);
    EXPECT_EQ(b.network().params().fnn5_anchor, a.network().params().fnn5_anchor);
    EXPECT_EQ(largest_output_difference(a.network(), b.network()), 0.0);
  }
}

// A tool change in the daemon: the other tool's learned model becomes the live
// one on the real-time path, without allocating and without a step in the
// override; a revert afterwards goes back to it, not to the old tool's rules.
TEST(FnnFeedController, AdoptModelMakesAnotherLearnedModelLiveWithoutAllocatingOrAStep) {
  FnnFeedController tool_a(FnnFeedControllerConfig{});
  FnnFeedController tool_b(FnnFeedControllerConfig{});
  StepLoad loop_a;
  loop_a.run(tool_a, 1500);
  StepLoad loop_b;
  loop_b.run(tool_b, 3000);
  const FnnModel b = tool_b.model();
  ASSERT_NE(b.params.we, tool_a.network().params().we);
  const double before = loop_a.override_pct;
  test::arm_allocation_counter();
  const bool adopted = tool_a.adopt_model(b.params, b.we_initial, b.learner, b.covariance[0]);
  const std::uint64_t allocations = test::disarm_allocation_counter();
  ASSERT_TRUE(adopted);
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(tool_a.network().params().we, b.params.we);
  EXPECT_EQ(tool_a.network().params().centre, b.params.centre);
  EXPECT_EQ(tool_a.learner().state().updates, b.learner.updates);
  EXPECT_EQ(tool_a.learner().rls(0).covariance(), b.covariance[0]);
  // At the reference the next command is the applied override plus the rules' ZO output: no jump.
  const double next = tool_a.step({750.0, 750.0, before, 0.008, true}).override_pct;
  EXPECT_NEAR(next, before, 0.5);
  for (int k = 0; k < 50; ++k) (void)tool_a.step({750.0 + 300.0 * std::sin(0.3 * k), 750.0, before, 0.008, true});
  tool_a.restore_checkpoint();
  EXPECT_EQ(tool_a.network().params().we, b.params.we);  // the adopted model is the checkpoint
}

TEST(FnnFeedController, AdoptModelOfAnotherShapeChangesNothing) {
  FnnFeedController gaussian(FnnFeedControllerConfig{});
  FnnFeedControllerConfig c;
  c.membership = MembershipKind::kFnn5;
  const FnnModel fnn5 = FnnFeedController(c).model();  // w23 and anchors: sizes differ
  const FnnParams before = gaussian.network().params();
  EXPECT_FALSE(gaussian.adopt_model(fnn5.params, fnn5.we_initial, fnn5.learner, fnn5.covariance[0]));
  const FnnModel same = gaussian.model();
  EXPECT_FALSE(gaussian.adopt_model(same.params, same.we_initial, same.learner, Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_EQ(gaussian.network().params().we, before.we);
  EXPECT_EQ(gaussian.network().params().w23, before.w23);
}

TEST(FnnFeedController, WarmStartLoadsALearnedModel) {
  FnnFeedController a(lagged_plant_config());
  LaggedPlant plant;
  double ov = 100;
  for (int k = 0; k < 500; ++k) {
    FeedControlInput in{plant.step(ov), 750.0, ov, 0.008, true};
    ov = a.step(in).override_pct;
  }
  FnnFeedController b(FnnFeedControllerConfig{});
  b.load_model(a.model());
  EXPECT_EQ(b.network().params().we, a.network().params().we);
  EXPECT_EQ(b.learner().state().phase, a.learner().state().phase);
  FnnModel wrong = a.model();
  wrong.shape.inputs = 3;
  EXPECT_THROW(b.load_model(wrong), std::invalid_argument);
}

// The model check compares the membership kind of each input: a mixed model
// loads into a controller of the same mix only, and the message names both.
TEST(FnnFeedController, WarmStartChecksTheMembershipOfEachInput) {
  const InputMemberships mixed = InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5});
  FnnFeedControllerConfig c;
  c.membership = mixed;
  FnnFeedController a(c);
  for (int k = 0; k < 200; ++k) {
    FeedControlInput in{750.0 + 200.0 * std::sin(0.1 * k), 750.0, 100.0, 0.008, true};
    (void)a.step(in);
  }
  const FnnModel m = a.model();
  EXPECT_EQ(m.params.w23.rows(), 7);  // rows for ec's terms only
  FnnFeedController same(c);
  same.load_model(m);
  EXPECT_EQ(same.network().params().w23, a.network().params().w23);
  for (const InputMemberships other :
       {InputMemberships(MembershipKind::kFnn5), InputMemberships(MembershipKind::kGaussian),
        InputMemberships::per_input({MembershipKind::kFnn5, MembershipKind::kGaussian})}) {
    FnnFeedControllerConfig oc;
    oc.membership = other;
    FnnFeedController b(oc);
    try {
      b.load_model(m);
      ADD_FAILURE() << "loaded a gaussian,fnn5 model into " << membership_list(b.network().shape());
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("membership gaussian,fnn5)"), std::string::npos) << what;
      EXPECT_NE(what.find("membership " + membership_list(b.network().shape()) + ")"), std::string::npos) << what;
    }
  }
}

TEST(FnnFeedControllerConfig, ProblemsNameTheField) {
  FnnFeedControllerConfig c;
  c.error_range_n = -1;
  c.learning_config.eps_sn = 1.0;
  const auto p = c.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "error_range_n = -1: must be in (0, 1e+06]");
  EXPECT_EQ(p[1], "learning.eps_sn = 1: must be in (0, 0.01)");
  EXPECT_THROW(FnnFeedController{c}, std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
