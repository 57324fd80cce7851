// Combined learning: the joint stability bound on every update, phase switching
// with hysteresis, the parameter guards, rejection of non-finite updates, and
// which cost converges faster.
#include "core/combined_learner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/fnn_defaults.hpp"

namespace cncfnn::core {
namespace {

FnnNetwork default_network() {
  FnnShape s;
  return FnnNetwork(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
}

/// A smooth target on the input plane the default network does not fit.
double target(const Eigen::Vector2d& x) { return 4.0 * std::tanh(0.3 * x(0) - 0.2 * x(1)) + 0.5; }

TEST(CombinedLearner, JointStabilityBoundHoldsOnEveryUpdateOfALongRandomRun) {
  for (auto mode : {RateMode::kFixed, RateMode::kOptimal}) {
    for (auto cost : {CostKind::kQuadratic, CostKind::kQuartic}) {
      FnnNetwork net = default_network();
      CombinedLearningConfig c;
      c.rate_mode = mode;
      c.cost = cost;
      c.eta_wa = c.eta_centre = c.eta_sigma = c.eta_wf = 5.0;  // far too large on purpose
      c.eps_ebp = 1e-12;  // stay in EBP
      c.eps_sn = 1e-13;
      CombinedLearner learner(net, c);
      std::mt19937 rng(42);
      std::uniform_real_distribution<double> u(-7.0, 7.0);
      int updates = 0, limited = 0;
      for (int k = 0; k < 20000; ++k) {
        Eigen::Vector2d x(u(rng), u(rng));
        Eigen::VectorXd e(1);
        e(0) = target(x) - net.forward(x)(0);
        const LearnResult r = learner.learn(net, e);
        ASSERT_EQ(r.phase, LearningPhase::kEbp);
        if (r.updated) {
          ++updates;
          ASSERT_LT(r.bound, 2.0) << "step " << k;
          ASSERT_LE(r.bound, c.max_step_fraction + 1e-12);
        }
        if (r.flags & kControllerFlagRateLimited) ++limited;
        ASSERT_TRUE(net.params().all_finite());
      }
      EXPECT_GT(updates, 19000);
      if (mode == RateMode::kFixed) {
        EXPECT_GT(limited, 0);  // the cap really acted
      }
    }
  }
}

TEST(CombinedLearner, OptimalRateKillsTheLinearisedErrorInOneSmallStep) {
  // B = 1 means e' = e (1 - B) = 0 to first order: check on a small error.
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.rate_mode = RateMode::kOptimal;
  c.step_fraction = 1.0;
  c.eps_ebp = 1e-30;
  c.eps_sn = 1e-31;
  CombinedLearner learner(net, c);
  Eigen::Vector2d x(1.3, -0.4);
  const double o = net.forward(x)(0);
  Eigen::VectorXd e(1);
  e(0) = 1e-4;
  const LearnResult r = learner.learn(net, e);
  ASSERT_TRUE(r.updated);
  const double after = (o + e(0)) - net.forward(x)(0);
  EXPECT_LT(std::abs(after), 1e-3 * e(0));
}

TEST(CombinedLearner, PhasesSwitchWithHysteresisAndReturnToEbpWhenTheErrorGrows) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.cost_filter = 1.0;  // unfiltered, so the test drives E directly
  CombinedLearner learner(net, c);
  Eigen::Vector2d x(0.5, 0.5);
  auto step = [&](double err) {
    net.forward(x);
    Eigen::VectorXd e(1);
    e(0) = err;
    return learner.learn(net, e).phase;
  };
  const double e_ebp = std::sqrt(2 * c.eps_ebp), e_sn = std::sqrt(2 * c.eps_sn);
  EXPECT_EQ(step(2 * e_ebp), LearningPhase::kEbp);
  EXPECT_EQ(step(0.9 * e_ebp), LearningPhase::kSn);       // E <= eps_ebp
  EXPECT_EQ(step(1.5 * e_ebp), LearningPhase::kSn);       // inside the hysteresis band
  EXPECT_EQ(step(0.9 * e_sn), LearningPhase::kConverged);  // E <= eps_sn
  EXPECT_EQ(step(2.0 * e_sn), LearningPhase::kConverged);  // below resume_sn_factor * eps_sn
  EXPECT_EQ(step(4.0 * e_sn), LearningPhase::kSn);        // 16 eps_sn > 10 eps_sn
  EXPECT_EQ(step(0.9 * e_sn), LearningPhase::kConverged);
  EXPECT_EQ(step(3.0 * e_ebp), LearningPhase::kEbp);      // 9 eps_ebp > 4 eps_ebp: back to EBP
}

TEST(CombinedLearner, ConvergedPhaseLeavesParametersAlone) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.cost_filter = 1.0;
  CombinedLearner learner(net, c);
  learner.set_phase(LearningPhase::kConverged);
  Eigen::Vector2d x(0.5, 0.5);
  net.forward(x);
  const FnnParams before = net.params();
  Eigen::VectorXd e(1);
  e(0) = 1e-3;
  EXPECT_FALSE(learner.learn(net, e).updated);
  EXPECT_EQ(net.params().we, before.we);
  EXPECT_EQ(net.params().centre, before.centre);
}

TEST(CombinedLearner, GuardsKeepWidthsCentresAndGainsInTheirSets) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.rate_mode = RateMode::kFixed;
  c.eta_wa = c.eta_centre = c.eta_sigma = c.eta_wf = 50.0;
  c.max_step_fraction = 1.9;
  c.eps_ebp = 1e-12;
  c.eps_sn = 1e-13;
  CombinedLearner learner(net, c);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  bool clamped = false;
  for (int k = 0; k < 5000; ++k) {
    Eigen::Vector2d x(u(rng), u(rng));
    Eigen::VectorXd e(1);
    e(0) = 30.0 * std::sin(0.7 * k);  // violent, inconsistent teacher
    net.forward(x);
    clamped |= (learner.learn(net, e).flags & kControllerFlagParamClamped) != 0;
    const FnnParams& p = net.params();
    for (int i = 0; i < 2; ++i) {
      ASSERT_GE(p.wa(i), c.gain_ratio_min * 1.0 - 1e-12);
      ASSERT_LE(p.wa(i), c.gain_ratio_max * 1.0 + 1e-12);
      for (int j = 0; j < 7; ++j) {
        ASSERT_GE(p.sigma(i, j), c.min_sigma);
        ASSERT_GE(p.centre(i, j), -kUniverse);
        ASSERT_LE(p.centre(i, j), kUniverse);
        if (j > 0) {
          ASSERT_GE(p.centre(i, j) - p.centre(i, j - 1), c.min_centre_gap - 1e-12);
        }
      }
    }
    ASSERT_GE(p.wf(0), c.gain_ratio_min - 1e-12);
    ASSERT_LE(p.wf(0), c.gain_ratio_max + 1e-12);
  }
  EXPECT_TRUE(clamped);
}

TEST(CombinedLearner, NonFiniteErrorIsRejectedAndTheLastGoodParametersKept) {
  FnnNetwork net = default_network();
  CombinedLearner learner(net, CombinedLearningConfig{});
  Eigen::Vector2d x(0.5, 0.5);
  net.forward(x);
  const FnnParams before = net.params();
  Eigen::VectorXd e(1);
  e(0) = std::numeric_limits<double>::infinity();
  const LearnResult r = learner.learn(net, e);
  EXPECT_TRUE(r.flags & kControllerFlagUpdateRejected);
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(net.params().we, before.we);
  EXPECT_EQ(net.params().sigma, before.sigma);
  e(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(learner.learn(net, e).flags & kControllerFlagUpdateRejected);
  EXPECT_TRUE(net.params().all_finite());
}

TEST(CombinedLearner, SnPhaseFitsConsequentsLikeLeastSquares) {
  // With antecedents fixed the output is linear in We: SN must fit a target that
  // is itself a rule table, to high accuracy.
  FnnNetwork net = default_network();
  FnnNetwork teacher = default_network();
  teacher.mutable_params().we *= -0.5;
  teacher.mutable_params().we.array() += 1.0;
  CombinedLearningConfig c;
  c.forgetting = 1.0;
  c.initial_covariance = 1e8;
  c.consequent_limit = 100.0;  // keep the guard out of the way: it would bias least squares
  CombinedLearner learner(net, c);
  learner.set_phase(LearningPhase::kSn);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector2d x(u(rng), u(rng));
    Eigen::VectorXd e(1);
    e(0) = teacher.forward(x)(0) - net.forward(x)(0);
    learner.sn_step(net, e);
  }
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector2d x(u(rng), u(rng));
    worst = std::max(worst, std::abs(teacher.forward(x)(0) - net.forward(x)(0)));
  }
  EXPECT_LT(worst, 1e-6);
}

/// Steps until the running mean of E over 50 samples is below `goal`.
int steps_to_converge(CostKind cost, RateMode mode) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.cost = cost;
  c.rate_mode = mode;
  c.eta_wa = 1e-3;
  c.eta_centre = c.eta_sigma = 0.05;
  c.eta_wf = 0.01;
  c.step_fraction = 0.05;
  c.eps_ebp = 1e-12;
  c.eps_sn = 1e-13;
  CombinedLearner learner(net, c);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  double window = 0;
  for (int k = 1; k <= 200000; ++k) {
    Eigen::Vector2d x(u(rng), u(rng));
    Eigen::VectorXd e(1);
    e(0) = target(x) - net.forward(x)(0);
    learner.ebp_step(net, e);
    window += (0.5 * e(0) * e(0) - window) / 50.0;
    if (k > 50 && window < 0.05) return k;
  }
  return 200000;
}

TEST(CombinedLearner, QuadraticCostConvergesFasterThanThePapersQuarticCost) {
  const int quad_fixed = steps_to_converge(CostKind::kQuadratic, RateMode::kFixed);
  const int quart_fixed = steps_to_converge(CostKind::kQuartic, RateMode::kFixed);
  const int quad_opt = steps_to_converge(CostKind::kQuadratic, RateMode::kOptimal);
  const int quart_opt = steps_to_converge(CostKind::kQuartic, RateMode::kOptimal);
  std::printf("steps to mean E < 0.05: fixed rates quadratic %d quartic %d; optimal rate quadratic %d quartic %d\n",
              quad_fixed, quart_fixed, quad_opt, quart_opt);
  EXPECT_LT(quad_fixed, quart_fixed);
  EXPECT_LT(quad_opt, quart_opt);
}

TEST(CombinedLearningConfig, ProblemsNameFieldValueAndRange) {
  CombinedLearningConfig c;
  c.max_step_fraction = 2.5;
  c.forgetting = 1.2;
  const auto p = c.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "max_step_fraction = 2.5: must be in (0, 2)");
  EXPECT_EQ(p[1], "forgetting = 1.2: must be in [0.5, 1]");
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core

namespace cncfnn::core {

// With FNN5 terms the EBP step moves centres and widths through the FNN5
// gradient and keeps the (not yet trained) component weights w23 as they are.
TEST(CombinedLearner, EbpWithFnn5TermsKeepsTheComponentWeightsAndStaysFinite) {
  FnnShape s;
  s.membership = MembershipKind::kFnn5;
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
  p.w23(3, 4) += 0.05;  // a non-default weight must survive learning
  FnnNetwork net(s, p);
  CombinedLearningConfig c;
  c.eps_ebp = 1e-12;
  c.eps_sn = 1e-13;
  CombinedLearner learner(net, c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector2d x(u(rng), u(rng));
    Eigen::VectorXd e(1);
    e(0) = 4.0 * std::tanh(0.3 * x(0) - 0.2 * x(1)) + 0.5 - net.forward(x)(0);
    const LearnResult r = learner.learn(net, e);
    if (r.updated) {
      ASSERT_LT(r.bound, 2.0) << "step " << k;
    }
    ASSERT_TRUE(net.params().all_finite());
  }
  EXPECT_EQ(net.params().w23, p.w23);
  EXPECT_GT((net.params().centre - p.centre).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace cncfnn::core
