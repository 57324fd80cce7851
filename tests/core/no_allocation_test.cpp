// After construction, forward passes and every kind of learning step allocate
// nothing (counted over 10^5 steps with replaced operator new and malloc).
#include <gtest/gtest.h>

#include <random>

#include "core/combined_learner.hpp"
#include "core/fnn_defaults.hpp"
#include "core/fnn_feed_controller.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cncfnn::core {
namespace {

// `steps` forward passes with EBP, SN and phase-switching updates in turn on a
// sin fit; a full FNN5 extrema refresh every `refresh_every` steps (0: none).
// Returns the allocations counted over them.
std::uint64_t count_learning_allocations(FnnNetwork& net, CombinedLearner& learner, int steps, unsigned seed,
                                         int refresh_every = 0) {
  const int n = net.shape().inputs;
  Eigen::VectorXd x(n), e(1);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-7.0, 7.0);
  test::arm_allocation_counter();
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) x(i) = u(rng);
    const double o = net.forward(x)(0);
    e(0) = std::sin(x(0)) - o;
    if (k % 3 == 0) {
      learner.ebp_step(net, e);
    } else if (k % 3 == 1) {
      learner.sn_step(net, e);
    } else {
      learner.learn(net, e);
    }
    if (refresh_every > 0 && k % refresh_every == 0) net.refresh_fnn5_extrema();
  }
  return test::disarm_allocation_counter();
}

TEST(NoAllocation, CounterSeesAnAllocation) {
  test::arm_allocation_counter();
  auto* v = new std::vector<double>(100);
  const auto n = test::disarm_allocation_counter();
  delete v;
  EXPECT_GE(n, 1u);  // the counter works, so zero below means zero
  test::arm_allocation_counter();
  Eigen::VectorXd x(50);
  EXPECT_GE(test::disarm_allocation_counter(), 1u);  // Eigen's malloc is seen too
}

TEST(NoAllocation, ForwardEbpAndSnStepsAllocateNothingOver100kSteps) {
  for (auto tn : {TNorm::kMin, TNorm::kProduct}) {
    for (int n : {2, 3}) {
      FnnShape s;
      s.inputs = n;
      s.tnorm = tn;
      FnnNetwork net(s, default_params(s, std::vector<double>(static_cast<std::size_t>(n), 1.0),
                                       std::vector<double>{1.0}));
      CombinedLearner learner(net, CombinedLearningConfig{});
      EXPECT_EQ(count_learning_allocations(net, learner, n == 2 ? 100000 : 20000, 1), 0u) << "inputs " << n;
    }
  }
}

// FNN5 terms (Lee-Teng) on every input and on one of the two (mixed):
// forward, backward, EBP with w23 and the round-robin extrema refresh, SN,
// and a full extrema refresh allocate nothing.
TEST(NoAllocation, Fnn5AndMixedForwardLearningStepsAndExtremaRefreshAllocateNothing) {
  const InputMemberships kinds[] = {
      MembershipKind::kFnn5, InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5}),
      InputMemberships::per_input({MembershipKind::kFnn5, MembershipKind::kGaussian})};
  for (const InputMemberships& kind : kinds) {
    for (auto tn : {TNorm::kMin, TNorm::kProduct}) {
      FnnShape s;
      s.tnorm = tn;
      s.membership = kind;
      FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
      CombinedLearner learner(net, CombinedLearningConfig{});
      const Eigen::MatrixXd start = net.params().w23;
      EXPECT_EQ(count_learning_allocations(net, learner, 20000, 2, 5000), 0u)
          << "t-norm " << to_string(tn) << ", " << membership_list(s);
      EXPECT_NE(net.params().w23, start);  // the w23 path really ran
    }
  }
}

// Checkpoint and restore copy the FNN5 anchors too (FnnParams::fnn5_anchor).
TEST(NoAllocation, FeedControllerWithFnn5OrMixedTermsStepsCheckpointsAndRestoresWithoutAllocating) {
  for (const InputMemberships kind :
       {InputMemberships(MembershipKind::kFnn5),
        InputMemberships::per_input({MembershipKind::kGaussian, MembershipKind::kFnn5})}) {
    FnnFeedControllerConfig cfg;
    cfg.membership = kind;
    FnnFeedController ctl(cfg);
    double force = 0, ov = 100;
    test::arm_allocation_counter();
    for (int k = 0; k < 20000; ++k) {
      force += 0.3 * (7.5 * ov * (k % 5000 < 2500 ? 1.0 : 1.4) - force);
      FeedControlInput in{force, 750.0, ov, 0.008, true};
      ov = ctl.step(in).override_pct;
      if (k % 1000 == 0) ctl.checkpoint();
      if (k % 7000 == 6999) ctl.restore_checkpoint();
    }
    EXPECT_EQ(test::disarm_allocation_counter(), 0u) << membership_list(ctl.network().shape());
  }
}

TEST(NoAllocation, CopyingTheCovarianceIntoAPresizedMatrixAllocatesNothing) {
  FnnShape s;
  FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
  CombinedLearner learner(net, CombinedLearningConfig{});
  Eigen::MatrixXd out(net.rules(), net.rules());
  test::arm_allocation_counter();
  learner.rls(0).copy_covariance(out);
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  EXPECT_EQ(out, learner.rls(0).covariance());
}

TEST(NoAllocation, FeedControllerStepCheckpointAndRestoreAllocateNothing) {
  FnnFeedController ctl(FnnFeedControllerConfig{});
  double force = 0, ov = 100;
  test::arm_allocation_counter();
  for (int k = 0; k < 100000; ++k) {
    force += 0.3 * (7.5 * ov * (k % 5000 < 2500 ? 1.0 : 1.4) - force);
    FeedControlInput in{force, 750.0, ov, 0.008, true};
    ov = ctl.step(in).override_pct;
    if (k % 1000 == 0) ctl.checkpoint();
    if (k % 25000 == 0) ctl.restore_checkpoint();
  }
  EXPECT_EQ(test::disarm_allocation_counter(), 0u);
}

}  // namespace
}  // namespace cncfnn::core
