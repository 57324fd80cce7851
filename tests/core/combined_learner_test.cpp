// Combined learning: the joint stability bound on every update, phase switching
// with hysteresis, the parameter guards, rejection of non-finite updates, and
// which cost converges faster.
#include "core/combined_learner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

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

/// One EBP step with every rate 0: the candidate is the network's parameters,
/// so only the guards act on it.
FnnParams guarded(FnnNetwork& net, const CombinedLearningConfig& base) {
  CombinedLearningConfig c = base;
  c.rate_mode = RateMode::kFixed;
  c.eta_wa = c.eta_centre = c.eta_sigma = c.eta_wf = 0.0;
  CombinedLearner learner(net, c);
  net.forward(Eigen::Vector2d(0.0, 0.0));
  Eigen::VectorXd e(1);
  e(0) = 1.0;
  EXPECT_TRUE(learner.ebp_step(net, e).updated);
  return net.params();
}

TEST(CombinedLearner, CentresPiledAtTheUpperEdgeAreOrderedInsideTheUniverse) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;  // min_centre_gap 0.25
  // Centre 5 closer than one gap to the edge: no room above it for centre 6.
  net.mutable_params().centre.row(0) << -6.0, -4.0, -2.0, 0.0, 2.0, 5.9, 6.0;
  const FnnParams p = guarded(net, c);
  // c6 at the edge, c5 one gap below it.
  const std::array<double, 7> want{-6.0, -4.0, -2.0, 0.0, 2.0, 5.75, 6.0};
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(p.centre(0, j), want[static_cast<std::size_t>(j)], 1e-12) << j;
  EXPECT_EQ(p.centre.row(1), default_network().params().centre.row(1));  // ordered already: untouched
}

TEST(CombinedLearner, CentresAllBeyondTheEdgeAreSpreadOverTheUniverseWhenTheGapLeavesNoRoom) {
  FnnNetwork net = default_network();
  CombinedLearningConfig c;
  c.min_centre_gap = 2.0;  // the largest gap 7 terms fit: 6 x 2 = 12
  net.mutable_params().centre.row(0).setConstant(9.0);
  const FnnParams p = guarded(net, c);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(p.centre(0, j), -6.0 + 2.0 * j, 1e-12) << j;
}

TEST(CombinedLearner, MinCentreGapTheTermsCannotFitInTheUniverseIsRejected) {
  FnnShape s;
  s.terms = 15;
  const FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
  CombinedLearningConfig c;
  c.min_centre_gap = 1.0;  // 14 gaps of 1 > 12
  try {
    CombinedLearner learner(net, c);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_centre_gap = 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("15 terms"), std::string::npos) << e.what();
  }
  c.min_centre_gap = 0.85;  // 11.9
  EXPECT_NO_THROW(CombinedLearner fits(net, c));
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

TEST(CombinedLearningConfig, NegativeOrNonFiniteW23RateIsRejectedByName) {
  CombinedLearningConfig c;
  c.eta_w23 = -1.0;
  c.weight_w23 = std::numeric_limits<double>::quiet_NaN();
  const auto p = c.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "eta_w23 = -1: must be in [0, 1e+12]");
  EXPECT_EQ(p[1], "weight_w23 = nan: must be in [0, 1e+12]");
}

}  // namespace
}  // namespace cncfnn::core

namespace cncfnn::core {
namespace {

// With FNN5 terms and eta_w23 = 0 the EBP step moves centres and widths
// through the FNN5 gradient and leaves the component weights w23 as they are.
TEST(CombinedLearner, EbpWithFnn5TermsAndZeroW23RateKeepsTheComponentWeights) {
  FnnShape s;
  s.membership = MembershipKind::kFnn5;
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
  p.w23(3, 4) += 0.05;  // a non-default weight must survive learning
  FnnNetwork net(s, p);
  CombinedLearningConfig c;
  c.eps_ebp = 1e-12;
  c.eps_sn = 1e-13;
  c.weight_w23 = 0.0;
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

FnnNetwork fnn5_network(unsigned seed, InputMemberships kinds = MembershipKind::kFnn5) {
  FnnShape s;
  s.membership = kinds;
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (Eigen::Index r = 0; r < p.w23.rows(); ++r) {
    for (Eigen::Index k = 0; k < p.w23.cols(); ++k) p.w23(r, k) += jitter(rng);
  }
  return FnnNetwork(s, p);
}

// The learner's w23 step is -eta_w23 dJ/dw23; recovered from the step it matches
// central differences of J = e^2 / 2 at the pre-step parameters (min t-norm,
// 2 x 7 FNN5 network, layer-E normalisation, eq. 22 normalised terms).
TEST(CombinedLearner, W23StepIsTheRateTimesTheFiniteDifferenceGradientOfTheCost) {
  FnnNetwork net = fnn5_network(3);
  CombinedLearningConfig c;
  c.rate_mode = RateMode::kFixed;
  c.eta_wa = c.eta_centre = c.eta_sigma = c.eta_wf = 0.0;
  c.eta_w23 = 1e-3;
  CombinedLearner learner(net, c);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-4.5, 4.5);
  int checked = 0, nonzero = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector2d x(u(rng), u(rng));
    const double y = target(x);
    FnnNetwork probe = net;
    Eigen::VectorXd e(1);
    e(0) = y - net.forward(x)(0);
    const Eigen::MatrixXd before = net.params().w23;
    const LearnResult r = learner.ebp_step(net, e);
    ASSERT_TRUE(r.updated);
    ASSERT_EQ(r.flags & kControllerFlagRateLimited, 0u);
    const Eigen::MatrixXd analytic = -(net.params().w23 - before) / c.eta_w23;
    auto cost = [&](Eigen::Index row, Eigen::Index k, double h) {
      double& w = probe.mutable_params().w23(row, k);
      const double saved = w;
      w = saved + h;
      const double up = 0.5 * std::pow(y - probe.forward(x)(0), 2);
      w = saved - h;
      const double down = 0.5 * std::pow(y - probe.forward(x)(0), 2);
      w = saved;
      return (up - down) / (2 * h);
    };
    for (Eigen::Index row = 0; row < before.rows(); ++row) {
      for (Eigen::Index k = 0; k < before.cols(); ++k) {
        const double numeric = cost(row, k, 1e-6);
        EXPECT_NEAR(analytic(row, k), numeric, 1e-6 * (1.0 + std::abs(numeric)))
            << "trial " << trial << " row " << row << " k " << k;
        ++checked;
        if (std::abs(numeric) > 1e-6) ++nonzero;
      }
    }
  }
  EXPECT_EQ(checked, 6 * 14 * kFnn5Components);
  EXPECT_GT(nonzero, 50);  // the check saw real gradients, not only zeros
}

// The FNN5 networks of the tests below: every input FNN5, and the two mixed ones.
const std::array<InputMemberships, 3> kFnn5Networks = {
    MembershipKind::kFnn5, InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5}),
    InputMemberships::per_input({MembershipKind::kFnn5, MembershipKind::kGaussian})};

std::string kinds_name(const FnnNetwork& net) { return membership_list(net.shape()); }

// Theorem 1 extended by the w23 share: B = sum_p eta_p (do/dw_p)^2 < 2 on every
// update, with rates 5x too large, recovered independently from the actual
// parameter change: dw_p = eta_p e do/dw_p, so sum_p dw_p do/dw_p / e = B.

TEST(CombinedLearner, JointBoundWithTheW23ShareHoldsOnEveryUpdateOfALongRandomRunAllFnn5AndMixed) {
  for (const InputMemberships& kinds : kFnn5Networks) {
    for (auto mode : {RateMode::kFixed, RateMode::kOptimal}) {
      FnnNetwork net = fnn5_network(11, kinds);
      SCOPED_TRACE(kinds_name(net));
      CombinedLearningConfig c;
      c.rate_mode = mode;
      c.eta_wa = c.eta_centre = c.eta_sigma = c.eta_wf = c.eta_w23 = 5.0;
      c.eps_ebp = 1e-12;  // stay in EBP
      c.eps_sn = 1e-13;
      // Loose guards, so that most updates are pure gradient steps to recover B from.
      c.min_sigma = 1e-3;
      c.min_centre_gap = 0.0;
      c.gain_ratio_min = 1e-3;
      c.gain_ratio_max = 1e3;
      CombinedLearner learner(net, c);
      const FnnParams start = net.params();
      std::mt19937 rng(13);
      std::uniform_real_distribution<double> u(-6.5, 6.5);
      FnnParams g(net.shape());
      Eigen::VectorXd one = Eigen::VectorXd::Ones(1);
      int recovered = 0, limited = 0;
      double worst = 0.0;
      for (int k = 0; k < 6000; ++k) {
        const Eigen::Vector2d x(u(rng), u(rng));
        Eigen::VectorXd e(1);
        e(0) = target(x) - net.forward(x)(0);
        net.backward(one, g);  // do/dw at the pre-step parameters
        const FnnParams before = net.params();
        const LearnResult r = learner.learn(net, e);
        ASSERT_EQ(r.phase, LearningPhase::kEbp);
        ASSERT_TRUE(net.params().all_finite());
        if (!r.updated) continue;
        ASSERT_LT(r.bound, 2.0) << "step " << k;
        if ((r.flags & kControllerFlagRateLimited) != 0) ++limited;
        if ((r.flags & kControllerFlagParamClamped) != 0 || std::abs(e(0)) < 1e-9) continue;
        const FnnParams& now = net.params();
        const double s = ((now.wa - before.wa).dot(g.wa) +
                          ((now.centre - before.centre).array() * g.centre.array()).sum() +
                          ((now.sigma - before.sigma).array() * g.sigma.array()).sum() +
                          (now.wf - before.wf).dot(g.wf) +
                          ((now.w23 - before.w23).array() * g.w23.array()).sum()) /
                         e(0);
        ASSERT_LT(s, 2.0) << "step " << k;
        EXPECT_NEAR(s, r.bound, 1e-9 * (1.0 + r.bound)) << "step " << k;
        worst = std::max(worst, s);
        ++recovered;
      }
      // With 5x rates the fixed mode often pushes centres into the universe edge
      // (guard acts, B not recoverable); the steps in between still count
      // (147 of them in the least lucky case, Gaussian e with FNN5 ec, optimal).
      EXPECT_GT(recovered, 100);
      if (mode == RateMode::kFixed) {
        EXPECT_GT(limited, 400);  // the cap really acted
      }
      EXPECT_GT((net.params().w23 - start.w23).cwiseAbs().maxCoeff(), 0.05);  // w23 really trained
      std::printf("%s mode %d: %d updates recovered, largest B %.6f\n", kinds_name(net).c_str(),
                  static_cast<int>(mode), recovered, worst);
    }
  }
}

// 1 input, 5 terms, product t-norm, fixed rates (SN fits We, EBP centres and
// widths at 1e-2): the same learner with Gaussian terms, FNN5 terms with w23
// frozen (eta_w23 = 0) and FNN5 terms with w23 trained. Lee-Teng's point:
// terms that need not be convex bells fit what the bells cannot.
double fit_mse(MembershipKind kind, double eta_w23, double (*f)(double)) {
  FnnShape s;
  s.inputs = 1;
  s.terms = 5;
  s.tnorm = TNorm::kProduct;
  s.membership = kind;
  FnnNetwork net(s, default_params(s, std::vector<double>{1.0}, std::vector<double>{1.0}));
  CombinedLearningConfig c;
  c.rate_mode = RateMode::kFixed;
  c.eta_wa = c.eta_wf = 0.0;
  c.eta_centre = c.eta_sigma = 1e-2;
  c.eta_w23 = eta_w23;
  CombinedLearner learner(net, c);
  std::vector<double> xs;
  for (int k = 0; k <= 120; ++k) xs.push_back(-6.0 + 0.1 * k);
  std::mt19937 rng(1);
  Eigen::VectorXd x(1), e(1);
  for (int epoch = 0; epoch < 150; ++epoch) {
    std::shuffle(xs.begin(), xs.end(), rng);
    for (double v : xs) {
      x(0) = v;
      e(0) = f(v) - net.forward(x)(0);
      learner.sn_step(net, e);
      e(0) = f(v) - net.forward(x)(0);
      learner.ebp_step(net, e);
    }
  }
  net.refresh_fnn5_extrema();
  double sum = 0.0;
  for (double v : xs) {
    x(0) = v;
    sum += std::pow(f(v) - net.forward(x)(0), 2);
  }
  return sum / static_cast<double>(xs.size());
}

double wave(double x) { return 4.0 * std::sin(0.8 * x); }
double ramp_with_kinks(double x) { return x < 0.0 ? -4.0 : (x < 3.0 ? 4.0 * std::sin(1.5 * x) : -2.0); }

TEST(CombinedLearner, TrainingW23FitsWhatGaussianTermsCannot) {
  struct Case {
    const char* name;
    double (*f)(double);
    double ratio;  // trained MSE must be below ratio x the better of the other two
  };
  for (const Case& k : {Case{"wave", wave, 0.2}, Case{"ramp with kinks", ramp_with_kinks, 0.6}}) {
    const double gaussian = fit_mse(MembershipKind::kGaussian, 0.0, k.f);
    const double frozen = fit_mse(MembershipKind::kFnn5, 0.0, k.f);
    const double trained = fit_mse(MembershipKind::kFnn5, 0.1, k.f);
    std::printf("%s: fit MSE Gaussian %.4g, FNN5 w23 frozen %.4g, FNN5 w23 trained %.4g\n", k.name, gaussian,
                frozen, trained);
    EXPECT_LT(trained, k.ratio * std::min(gaussian, frozen)) << k.name;
  }
}

// Eq. (22) in the Zhou network: after a long run every FNN5 term is within
// [0, 1] on its whole interval [C - 2 sigma, C + 2 sigma] up to the drift since
// its last round-robin refresh, and exactly after a refresh. All-FNN5 and both
// mixed networks (the round robin covers the FNN5 terms only).
TEST(CombinedLearner, EveryFnn5MembershipStaysInTheUnitIntervalAfterALongTrainingRunAllFnn5AndMixed) {
  for (const InputMemberships& kinds : kFnn5Networks) {
    FnnNetwork net = fnn5_network(17, kinds);
    SCOPED_TRACE(kinds_name(net));
    CombinedLearningConfig c;
    c.eps_ebp = 1e-12;
    c.eps_sn = 1e-13;
    CombinedLearner learner(net, c);
    const Eigen::MatrixXd start = net.params().w23;
    std::mt19937 rng(19);
    std::uniform_real_distribution<double> u(-6.5, 6.5);
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector2d x(u(rng), u(rng));
      Eigen::VectorXd e(1);
      e(0) = target(x) + std::sin(2.0 * x(0)) - net.forward(x)(0);
      learner.learn(net, e);
    }
    EXPECT_EQ(net.fnn5_term_count(), net.shape().fnn5_inputs() * 7);
    EXPECT_GT((net.params().w23 - start).cwiseAbs().maxCoeff(), 0.1);  // terms really reshaped
    auto excursion = [&net]() {
      double worst = 0.0, lo = 1e9, hi = -1e9;
      for (int i = 0; i < 2; ++i) {
        if (net.shape().membership_of(i) != MembershipKind::kFnn5) continue;
        for (int j = 0; j < 7; ++j) {
          const Fnn5Membership m = net.fnn5_membership(i, j);
          for (int p = 0; p <= 4000; ++p) {
            const double v = m.value(m.lower() + (m.upper() - m.lower()) * p / 4000.0);
            worst = std::max({worst, -v, v - 1.0});
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
        }
      }
      return std::array<double, 3>{worst, lo, hi};
    };
    const auto stale = excursion();
    net.refresh_fnn5_extrema();
    const auto fresh = excursion();
    std::printf("%s outside [0, 1]: %.3g before the final refresh, %.3g after\n", kinds_name(net).c_str(),
                stale[0], fresh[0]);
    EXPECT_LT(stale[0], 0.02);
    EXPECT_LT(fresh[0], 1e-12);
    EXPECT_NEAR(fresh[1], 0.0, 1e-6);  // tight: the range really is [0, 1]
    EXPECT_NEAR(fresh[2], 1.0, 1e-6);
  }
}

// A mixed network trains: CL (SN on We, EBP on centres, widths and the FNN5
// input's w23) fits a smooth target on a 21 x 21 grid from Table 1's rule
// table, and the FNN5 input's component weights really move.
TEST(CombinedLearner, MixedNetworksFitASmoothTargetOnAGrid) {
  for (std::size_t n = 1; n < kFnn5Networks.size(); ++n) {
    FnnShape s;
    s.membership = kFnn5Networks[n];
    SCOPED_TRACE(membership_list(s));
    FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
    const Eigen::MatrixXd w23_start = net.params().w23;
    CombinedLearningConfig c;
    c.rate_mode = RateMode::kFixed;
    c.eta_wa = c.eta_wf = 0.0;
    c.eta_centre = c.eta_sigma = 1e-2;
    c.eta_w23 = 0.1;
    CombinedLearner learner(net, c);
    auto f = [](const Eigen::Vector2d& x) { return target(x) + std::sin(x(0)); };
    std::vector<Eigen::Vector2d> xs;
    for (int a = 0; a <= 20; ++a) {
      for (int b = 0; b <= 20; ++b) xs.emplace_back(-5.0 + 0.5 * a, -5.0 + 0.5 * b);
    }
    auto mse = [&]() {
      double sum = 0.0;
      for (const auto& x : xs) sum += std::pow(f(x) - net.forward(x)(0), 2);
      return sum / static_cast<double>(xs.size());
    };
    const double before = mse();
    std::mt19937 rng(1);
    Eigen::VectorXd e(1);
    for (int epoch = 0; epoch < 20; ++epoch) {
      std::shuffle(xs.begin(), xs.end(), rng);
      for (const auto& x : xs) {
        e(0) = f(x) - net.forward(x)(0);
        learner.sn_step(net, e);
        e(0) = f(x) - net.forward(x)(0);
        const LearnResult r = learner.ebp_step(net, e);
        ASSERT_LT(r.bound, 2.0);
      }
    }
    const double after = mse();
    std::printf("%s: grid MSE %.4g before, %.4g after 20 epochs\n", membership_list(s).c_str(), before, after);
    EXPECT_LT(after, 1e-3 * before);
    EXPECT_GT((net.params().w23 - w23_start).cwiseAbs().maxCoeff(), 0.01);
  }
}

}  // namespace
}  // namespace cncfnn::core
