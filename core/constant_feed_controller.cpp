#include "core/constant_feed_controller.hpp"

#include <stdexcept>

namespace cncfnn::core {

ConstantFeedController::ConstantFeedController(const ConstantFeedControllerConfig& config)
    : override_pct_(config.override_pct) {
  if (!(config.override_pct >= 0.0 && config.override_pct <= 254.0)) {
    throw std::invalid_argument("ConstantFeedController: override_pct must be in [0, 254]");
  }
}

void ConstantFeedController::reset(double /*override_pct*/) noexcept {}

FeedControlOutput ConstantFeedController::step(const FeedControlInput& /*in*/) noexcept {
  FeedControlOutput out;
  out.override_pct = override_pct_;
  out.phase = LearningPhase::kFrozen;
  return out;
}

}  // namespace cncfnn::core
