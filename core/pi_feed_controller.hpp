#pragma once
// Fixed-gain PI controller of the feed-rate override, velocity form:
//   e_k = F_ref - F_k            (force below the reference -> feed up)
//   u_k = u_{k-1} + Kp (e_k - e_{k-1}) + Ki dt e_k,  clamped to [min, max].
// Anti-windup: when the override the CNC applied (FeedControlInput::
// applied_override_pct, after the supervisor's clamps, slew limit and 1 %
// quantisation) differs from the controller's own u_{k-1} by more than
// windup_tolerance_pct, u_{k-1} is re-based on the applied value, so the
// integral never runs away from what the machine really does. The tolerance
// (> 0.5 %) keeps 1 % quantisation from wiping out small integral steps.
// No learning: phase is always kFrozen.

#include "core/feed_controller.hpp"

namespace cncfnn::core {

struct PiFeedControllerConfig {
  double kp_pct_per_n = 0.3;        ///< proportional gain, % override per N (tuned: docs/simulation.md)
  double ki_pct_per_n_s = 2.5;      ///< integral gain, % override per N per s
  double min_override_pct = 10.0;
  double max_override_pct = 200.0;
  double windup_tolerance_pct = 1.5;
  /// Gains from core/pi_margin_tuning.hpp; only changes name() to "pi_gpm".
  bool tuned_from_margins = false;
};

class PiFeedController final : public FeedController {
 public:
  /// Throws std::invalid_argument for negative gains or min > max.
  explicit PiFeedController(const PiFeedControllerConfig& config);

  [[nodiscard]] std::string_view name() const noexcept override {
    return config_.tuned_from_margins ? "pi_gpm" : "pi";
  }
  void reset(double override_pct) noexcept override;
  [[nodiscard]] FeedControlOutput step(const FeedControlInput& in) noexcept override;

 private:
  PiFeedControllerConfig config_;
  double u_pct_ = 100.0;
  double e_prev_n_ = 0.0;
  bool has_prev_ = false;
};

}  // namespace cncfnn::core
