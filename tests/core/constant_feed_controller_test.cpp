#include "core/constant_feed_controller.hpp"

#include <gtest/gtest.h>

namespace cncfnn::core {
namespace {

TEST(ConstantFeedController, AlwaysCommandsTheConfiguredOverride) {
  ConstantFeedController c({85.0});
  c.reset(140.0);
  for (const double force : {0.0, 750.0, 5000.0}) {
    FeedControlInput in;
    in.force_n = force;
    in.reference_n = 750.0;
    in.applied_override_pct = 50.0;
    in.dt_s = 0.008;
    const FeedControlOutput out = c.step(in);
    EXPECT_DOUBLE_EQ(out.override_pct, 85.0);
    EXPECT_EQ(out.phase, LearningPhase::kFrozen);
    EXPECT_EQ(out.flags, kControllerFlagNone);
  }
  EXPECT_EQ(c.name(), "constant");
}

TEST(ConstantFeedController, RejectsOverrideOutsideTheFanucRange) {
  EXPECT_THROW(ConstantFeedController({255.0}), std::invalid_argument);
  EXPECT_THROW(ConstantFeedController({-1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
