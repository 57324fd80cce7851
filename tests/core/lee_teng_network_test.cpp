#include "core/lee_teng_network.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace cncfnn::core {
namespace {

LeeTengNetwork mixed_network() {
  const std::array<LeeTengInputSpec, 2> inputs{
      LeeTengInputSpec{-1.0, 1.0, 3, LeeTengTermKind::kGaussian},
      LeeTengInputSpec{0.0, 2.0, 3, LeeTengTermKind::kFnn5}};
  return LeeTengNetwork(inputs, LeeTengOptions{});
}

void randomise(LeeTengNetwork& net, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  std::vector<double> theta(static_cast<std::size_t>(net.parameter_count()));
  net.parameters(theta);
  for (double& v : theta) {
    v += jitter(rng);
  }
  for (int j = 0; j < net.rule_count(); ++j) {
    theta[static_cast<std::size_t>(j)] = 3.0 * jitter(rng);
  }
  net.set_parameters(theta);
}

double target_fn(double a, double b) { return std::sin(2.0 * a) * std::cos(b) + 0.3; }

}  // namespace

TEST(LeeTengNetwork, OneRulePerCombinationOfTerms) {
  const LeeTengNetwork net = mixed_network();
  EXPECT_EQ(net.rule_count(), 9);
  // 9 w45 + 3 Gaussian terms x (centre, sigma) + 3 FNN5 terms x (9 w23 + zeta).
  EXPECT_EQ(net.parameter_count(), 9 + 3 * 2 + 3 * 10);
}

TEST(LeeTengNetwork, ForwardIsTheProductTNormSumOfEq1) {
  LeeTengNetwork net = mixed_network();
  randomise(net, 1);
  std::vector<double> theta(static_cast<std::size_t>(net.parameter_count()));
  net.parameters(theta);
  const std::array<double, 2> x{0.3, 1.4};
  double y = 0.0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      y += theta[static_cast<std::size_t>(a * 3 + b)] * net.membership(0, a, x[0]) *
           net.membership(1, b, x[1]);
    }
  }
  EXPECT_NEAR(net.evaluate(x), y, 1e-14);
}

TEST(LeeTengNetwork, GradientMatchesCentralDifferencesForEveryParameter) {
  LeeTengNetwork net = mixed_network();
  randomise(net, 2);
  const int n = net.parameter_count();
  std::vector<double> theta(static_cast<std::size_t>(n));
  std::vector<double> grad(static_cast<std::size_t>(n));
  net.parameters(theta);
  const double h = 1e-6;
  for (const std::array<double, 2> x : {std::array{0.3, 1.4}, std::array{-0.8, 0.2},
                                        std::array{0.95, 1.9}}) {
    net.set_parameters(theta);
    net.gradient(x, grad);
    for (int p = 0; p < n; ++p) {
      std::vector<double> t = theta;
      t[static_cast<std::size_t>(p)] += h;
      net.set_parameters(t);
      const double up = net.evaluate(x);
      t[static_cast<std::size_t>(p)] -= 2.0 * h;
      net.set_parameters(t);
      const double down = net.evaluate(x);
      EXPECT_NEAR(grad[static_cast<std::size_t>(p)], (up - down) / (2.0 * h), 1e-7)
          << "parameter " << p << " at (" << x[0] << ", " << x[1] << ")";
    }
  }
}

// The bound is checked independently of the reported figure: from the actual
// parameter change, sum_p dtheta_p dy/dtheta_p / e = sum_g eta_g |dy/dtheta_g|^2.
TEST(LeeTengNetwork, Theorem1ConvergenceConditionHoldsOnEveryUpdateEvenWithHugeRates) {
  LeeTengNetwork net = mixed_network();
  LeeTengTraining training;
  training.rates = {50.0, 50.0, 5.0, 5.0, 5.0};  // far beyond the bound
  const int n = net.parameter_count();
  std::vector<double> before(static_cast<std::size_t>(n));
  std::vector<double> after(static_cast<std::size_t>(n));
  std::vector<double> grad(static_cast<std::size_t>(n));
  int capped = 0;
  double worst = 0.0;
  for (int epoch = 0; epoch < 20; ++epoch) {
    for (int s = 0; s < 25; ++s) {
      const std::array<double, 2> x{-1.0 + 0.08 * s, 2.0 * ((s * 7) % 25) / 24.0};
      net.parameters(before);
      net.gradient(x, grad);
      const LeeTengStep step = net.train_step(x, target_fn(x[0], x[1]), training);
      net.parameters(after);
      if (std::abs(step.error) < 1e-9) {
        continue;
      }
      double sum = 0.0;
      for (int p = 0; p < n; ++p) {
        sum += (after[static_cast<std::size_t>(p)] - before[static_cast<std::size_t>(p)]) *
               grad[static_cast<std::size_t>(p)] / step.error;
      }
      // Sigma is floored in set_parameters; allow rounding only.
      ASSERT_LT(sum, LeeTengNetwork::kTheorem1Limit) << "epoch " << epoch << " sample " << s;
      EXPECT_NEAR(sum, step.convergence_sum, 1e-6 * (1.0 + sum));
      worst = std::max(worst, sum);
      capped += step.rate_scale < 1.0 ? 1 : 0;
    }
  }
  EXPECT_GT(capped, 0);  // the rates really were too large: the guard acted
  EXPECT_GT(worst, 0.5);
}

TEST(LeeTengNetwork, OptimalRateZeroesTheSampleErrorWhenOnlyConsequentsLearn) {
  LeeTengNetwork net = mixed_network();
  randomise(net, 4);
  LeeTengTraining training;
  training.rates = {0.1, 0.0, 0.0, 0.0, 0.0};
  training.rule = LeeTengRateRule::kOptimal;
  const std::array<double, 2> x{0.2, 0.7};
  const LeeTengStep step = net.train_step(x, 1.7, training);
  EXPECT_GT(std::abs(step.error), 0.1);
  EXPECT_NEAR(step.convergence_sum, 1.0, 1e-12);
  EXPECT_NEAR(net.evaluate(x), 1.7, 1e-12);  // y is linear in w45: one NLMS step is exact
}

TEST(LeeTengNetwork, Fnn5TrainingReducesTheErrorMonotonicallyEnoughToLearn) {
  LeeTengNetwork net = mixed_network();
  Eigen::MatrixXd xs(25, 2);
  Eigen::VectorXd ys(25);
  for (int s = 0; s < 25; ++s) {
    xs(s, 0) = -1.0 + 0.5 * (s / 5);
    xs(s, 1) = 0.5 * (s % 5);
    ys(s) = target_fn(xs(s, 0), xs(s, 1));
  }
  LeeTengTraining training;
  const double start = net.mse(xs, ys);
  for (int epoch = 0; epoch < 200; ++epoch) {
    const double worst = net.train_epoch(xs, ys, training);
    ASSERT_LT(worst, LeeTengNetwork::kTheorem1Limit);
  }
  EXPECT_LT(net.mse(xs, ys), 0.1 * start);
}

TEST(LeeTengNetwork, NormalisationPutsEveryFnn5TermInUnitIntervalAndMovesScaleIntoW45) {
  const std::array<LeeTengInputSpec, 1> inputs{LeeTengInputSpec{0.0, 1.0, 3, LeeTengTermKind::kFnn5}};
  LeeTengOptions options;
  options.normalisation = Fnn5Normalisation::kContainUnit;
  options.fnn5_form = Fnn5Form::kExpansion;  // the paper's form: scale moves into w45
  LeeTengNetwork net(inputs, options);
  std::vector<double> theta(static_cast<std::size_t>(net.parameter_count()));
  net.parameters(theta);
  for (int j = 0; j < 3; ++j) {
    theta[static_cast<std::size_t>(j)] = 1.0 + j;
  }
  for (int k = 0; k < 9; ++k) {
    theta[static_cast<std::size_t>(3 + k)] *= 3.0;  // term 0 now peaks near 3, min > 0
  }
  net.set_parameters(theta);
  std::vector<double> before;
  for (double x = 0.0; x <= 1.0; x += 0.05) {
    before.push_back(net.evaluate(std::array{x}));
  }
  net.normalise_memberships();
  std::size_t i = 0;
  for (double x = 0.0; x <= 1.0; x += 0.05) {
    EXPECT_NEAR(net.evaluate(std::array{x}), before[i++], 1e-12);  // shift 0: output kept
  }
  for (int t = 0; t < 3; ++t) {
    const auto e = net.fnn5_term(0, t)->extrema(0.0, 1.0);  // over the input's range
    EXPECT_GE(e.min_value, -1e-12);
    EXPECT_LE(e.max_value, 1.0 + 1e-12);
  }
}

TEST(LeeTengNetwork, NormalisedFormKeepsEveryMembershipInUnitIntervalThroughTraining) {
  LeeTengNetwork net = mixed_network();  // default: eq. (22) built into each FNN5 term
  Eigen::MatrixXd xs(25, 2);
  Eigen::VectorXd ys(25);
  for (int s = 0; s < 25; ++s) {
    xs(s, 0) = -1.0 + 0.5 * (s / 5);
    xs(s, 1) = 0.5 * (s % 5);
    ys(s) = 3.0 * target_fn(xs(s, 0), xs(s, 1));
  }
  LeeTengTraining training;
  training.rule = LeeTengRateRule::kOptimal;
  for (int epoch = 0; epoch < 50; ++epoch) {
    (void)net.train_epoch(xs, ys, training);
    for (int t = 0; t < 3; ++t) {
      for (int i = 0; i <= 400; ++i) {
        const double x = 2.0 * i / 400.0;  // input 1 spans [0, 2]
        const double v = net.membership(1, t, x);
        ASSERT_GE(v, -1e-9) << "epoch " << epoch << " term " << t << " x " << x;
        ASSERT_LE(v, 1.0 + 1e-9) << "epoch " << epoch << " term " << t << " x " << x;
      }
    }
  }
}

TEST(LeeTengNetwork, RejectsBadInputSpecNamingTheInput) {
  const std::array<LeeTengInputSpec, 2> inputs{LeeTengInputSpec{-1.0, 1.0, 3},
                                               LeeTengInputSpec{1.0, 1.0, 3}};
  try {
    const LeeTengNetwork net(inputs, LeeTengOptions{});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("input 1"), std::string::npos) << e.what();
  }
  const std::array<LeeTengInputSpec, 1> one_term{LeeTengInputSpec{-1.0, 1.0, 1}};
  EXPECT_THROW(LeeTengNetwork(one_term, LeeTengOptions{}), std::invalid_argument);
}

}  // namespace cncfnn::core

namespace cncfnn::core {

// Smoke version of the reproduction (tools/cncfnn-leeteng example2, same
// fixed choices): FNN5 with 9 rules learns the unit step on [-1, 1] from 41
// samples to below the paper's 1.7e-4 in 1000 epochs, every update within
// Theorem 1, every membership normalised.
TEST(LeeTengNetwork, Example2Fnn5BeatsThePapersStepFunctionError) {
  const std::array<LeeTengInputSpec, 1> inputs{LeeTengInputSpec{-1.0, 1.0, 9, LeeTengTermKind::kFnn5}};
  LeeTengNetwork net(inputs, LeeTengOptions{});
  Eigen::MatrixXd xs(41, 1);
  Eigen::VectorXd ys(41);
  for (int p = 0; p < 41; ++p) {
    xs(p, 0) = -1.0 + 0.05 * p;
    ys(p) = xs(p, 0) < 0.0 ? 0.0 : 1.0;
  }
  LeeTengTraining training;
  training.rule = LeeTengRateRule::kOptimal;
  training.max_rate_scale = 50.0;
  training.rates = {0.1, 0.1, 0.0, 0.0, 0.0};
  for (int epoch = 0; epoch < 1000; ++epoch) {
    ASSERT_LT(net.train_epoch(xs, ys, training), LeeTengNetwork::kTheorem1Limit);
  }
  EXPECT_LT(net.mse(xs, ys), 1.7e-4);
  for (int t = 0; t < 9; ++t) {
    const Fnn5Membership* term = net.fnn5_term(0, t);
    const double from = std::max(-1.0, term->lower());
    const double to = std::min(1.0, term->upper());
    double lo = 1e9;
    double hi = -1e9;
    for (int i = 0; i <= 2000; ++i) {
      const double v = net.membership(0, t, from + (to - from) * i / 2000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_GE(lo, -1e-9) << "term " << t;
    EXPECT_LE(hi, 1.0 + 1e-9) << "term " << t;
    EXPECT_LT(lo, 1e-3) << "term " << t;  // and the range is really [0, 1]
    EXPECT_GT(hi, 1.0 - 1e-3) << "term " << t;
  }
}

}  // namespace cncfnn::core

namespace cncfnn::core {

// The plain-Gaussian baseline of Example 3 (tools/cncfnn-leeteng example3, same
// fixed choices: [-1, 1]^2 on a 21 x 21 grid, sigma = spacing, rates 0.03 / 0.01
// within Theorem 1): 3 x 3 rules reach the paper's 8.1e-3 in 1000 epochs.
TEST(LeeTengNetwork, Example3PlainFnnWithNineRulesReachesThePapersError) {
  const std::array<LeeTengInputSpec, 2> inputs{LeeTengInputSpec{-1.0, 1.0, 3, LeeTengTermKind::kGaussian},
                                               LeeTengInputSpec{-1.0, 1.0, 3, LeeTengTermKind::kGaussian}};
  LeeTengNetwork net(inputs, LeeTengOptions{});
  constexpr int kSide = 21;
  Eigen::MatrixXd xs(kSide * kSide, 2);
  Eigen::VectorXd ys(kSide * kSide);
  for (int a = 0; a < kSide; ++a) {
    for (int b = 0; b < kSide; ++b) {
      const int p = a * kSide + b;
      xs(p, 0) = -1.0 + 2.0 * a / (kSide - 1);
      xs(p, 1) = -1.0 + 2.0 * b / (kSide - 1);
      ys(p) = std::sin(M_PI * std::sqrt(2.0 * (xs(p, 0) * xs(p, 0) + xs(p, 1) * xs(p, 1)) + 1.0)) / 2.0;
    }
  }
  LeeTengTraining training;
  training.rule = LeeTengRateRule::kGivenWithinTheorem1;
  training.rates = {0.03, 0.0, 0.0, 0.01, 0.01};
  const double start = net.mse(xs, ys);
  for (int epoch = 0; epoch < 1000; ++epoch) {
    ASSERT_LT(net.train_epoch(xs, ys, training), LeeTengNetwork::kTheorem1Limit);
  }
  EXPECT_LT(net.mse(xs, ys), 8.1e-3);
  EXPECT_LT(net.mse(xs, ys), 0.5 * start);
}

}  // namespace cncfnn::core
