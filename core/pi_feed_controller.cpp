#include "core/pi_feed_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cncfnn::core {

PiFeedController::PiFeedController(const PiFeedControllerConfig& config) : config_(config) {
  if (!(config.kp_pct_per_n >= 0.0) || !(config.ki_pct_per_n_s >= 0.0) ||
      !(config.min_override_pct <= config.max_override_pct) || !(config.windup_tolerance_pct > 0.0)) {
    throw std::invalid_argument("PiFeedController: gains must be >= 0, min <= max, tolerance > 0");
  }
  reset(100.0);
}

void PiFeedController::reset(double override_pct) noexcept {
  u_pct_ = std::clamp(std::isfinite(override_pct) ? override_pct : 100.0, config_.min_override_pct,
                      config_.max_override_pct);
  has_prev_ = false;
}

FeedControlOutput PiFeedController::step(const FeedControlInput& in) noexcept {
  FeedControlOutput out;
  out.phase = LearningPhase::kFrozen;
  if (!std::isfinite(in.force_n) || !std::isfinite(in.reference_n) || !std::isfinite(in.dt_s) || in.dt_s <= 0.0) {
    out.override_pct = u_pct_;
    out.flags = kControllerFlagBadInput;
    return out;
  }
  if (std::isfinite(in.applied_override_pct) &&
      std::abs(u_pct_ - in.applied_override_pct) > config_.windup_tolerance_pct) {
    u_pct_ = in.applied_override_pct;
  }
  const double e = in.reference_n - in.force_n;
  const double de = has_prev_ ? e - e_prev_n_ : 0.0;
  u_pct_ = std::clamp(u_pct_ + config_.kp_pct_per_n * de + config_.ki_pct_per_n_s * in.dt_s * e,
                      config_.min_override_pct, config_.max_override_pct);
  e_prev_n_ = e;
  has_prev_ = true;
  out.override_pct = u_pct_;
  return out;
}

}  // namespace cncfnn::core
