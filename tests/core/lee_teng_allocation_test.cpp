// The Lee-Teng pieces allocate nothing after construction: FNN5 terms, the
// product t-norm network's evaluation and learning steps, and FNN5 terms
// inside the Zhou network with its learner.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "core/combined_learner.hpp"
#include "core/fnn5_membership.hpp"
#include "core/fnn_defaults.hpp"
#include "core/gain_phase_margin.hpp"
#include "core/lee_teng_network.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cncfnn::core {

TEST(LeeTengAllocation, Fnn5TermEvaluationGradientAndNormalisationAllocateNothing) {
  Fnn5Membership term(0.5, 0.8);
  Fnn5Gradient g;
  double sink = 0.0;
  test::arm_allocation_counter();
  for (int k = 0; k < 20000; ++k) {
    const double x = -1.0 + 1e-4 * k;
    sink += term.value(x) + term.derivative(x);
    term.gradient(x, g);
    term.weights()[3] += 1e-7 * g.d_weights[3];
    if (k % 1000 == 0) {
      (void)term.normalise(Fnn5Normalisation::kMinMax);
    }
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(LeeTengAllocation, NetworkEvaluateAndTrainStepsAllocateNothing) {
  const std::array<LeeTengInputSpec, 2> inputs{
      LeeTengInputSpec{-1.0, 1.0, 3, LeeTengTermKind::kFnn5},
      LeeTengInputSpec{-1.0, 1.0, 4, LeeTengTermKind::kGaussian}};
  LeeTengNetwork net(inputs, LeeTengOptions{});
  LeeTengTraining training;
  training.rates = {0.1, 0.1, 0.0, 0.05, 0.05};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double sink = 0.0;
  test::arm_allocation_counter();
  for (int k = 0; k < 20000; ++k) {
    const std::array<double, 2> x{u(rng), u(rng)};
    sink += net.evaluate(x);
    (void)net.train_step(x, x[0] * x[1], training);
    if (k % 500 == 0) {
      net.normalise_memberships();
    }
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(LeeTengAllocation, MarginSolverAllocatesNothing) {
  const DeadTimePlant plant = DeadTimePlant::first_order(-1.0, -1.0, 0.2);
  test::arm_allocation_counter();
  const GainPhaseMargins m = compute_margins(plant, PiGains{2.311, 4.4956});
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  EXPECT_TRUE(m.valid());
}

TEST(LeeTengAllocation, ZhouNetworkWithFnn5TermsLearnsWithoutAllocating) {
  FnnShape s;
  s.membership = MembershipKind::kFnn5;
  FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
  CombinedLearner learner(net, CombinedLearningConfig{});
  Eigen::VectorXd x(2);
  Eigen::VectorXd e(1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  test::arm_allocation_counter();
  for (int k = 0; k < 20000; ++k) {
    x << u(rng), u(rng);
    e(0) = std::tanh(0.3 * x(0)) - net.forward(x)(0);
    (void)learner.learn(net, e);
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  EXPECT_TRUE(net.params().all_finite());
}

}  // namespace cncfnn::core
