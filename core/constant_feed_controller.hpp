#pragma once
// "No control": the override a shop would set by hand and leave, so the
// programmed feed (conservative for the deepest cut) runs unchanged.

#include "core/feed_controller.hpp"

namespace cncfnn::core {

struct ConstantFeedControllerConfig {
  double override_pct = 100.0;
};

class ConstantFeedController final : public FeedController {
 public:
  /// Throws std::invalid_argument for an override outside 0..254 %.
  explicit ConstantFeedController(const ConstantFeedControllerConfig& config);

  [[nodiscard]] std::string_view name() const noexcept override { return "constant"; }
  /// Ignored: the override never changes.
  void reset(double override_pct) noexcept override;
  [[nodiscard]] FeedControlOutput step(const FeedControlInput& in) noexcept override;

 private:
  double override_pct_;
};

}  // namespace cncfnn::core
