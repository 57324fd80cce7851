#include "core/learning_phase.hpp"

#include <gtest/gtest.h>

namespace cncfnn::core {

TEST(LearningPhase, NamesAreStableForTracesAndTelemetry) {
  EXPECT_EQ(to_string(LearningPhase::kFrozen), "frozen");
  EXPECT_EQ(to_string(LearningPhase::kEbp), "ebp");
  EXPECT_EQ(to_string(LearningPhase::kSn), "sn");
  EXPECT_EQ(to_string(LearningPhase::kConverged), "converged");
}

}  // namespace cncfnn::core
