#pragma once
// An analysis device, not a controller to run a machine with: it measures the
// overshoot floor of a loop, the least force overshoot any feedback
// controller can reach after a depth step-up in that loop.
//
// It regulates like the PI controller until the force has been settled for
// arm_time_s. From then on, the first controller step that sees the force
// more than trigger_pct above the reference commands min_override_pct and
// holds it until the force is back below the reference; then the PI takes
// over again from the applied override and the device re-arms once settled.
// No causal controller can do better on that step: before the force crossed
// the trigger it had no sign of the step (it would have held the reference
// like this one), and after it no feed can be lower than the minimum. The
// loop's own limits still apply to it: the supervisor's slew limit, the PMC
// scan, the feed drive's dead time, lag and acceleration limit, and the
// conditioning delay. So the peak it lets through is the floor the physics
// and the CNC set, up to the state at the step (feed, tooth phase). The
// trigger is low (1 %, still above what the amplifier noise reaches in a
// settled cut): a step now rises over several teeth as the cutter's disks
// meet it, and with a 2 % trigger the device reacted a tooth late, so that
// controllers reading the first rise got up to 1.6 points under it
// (docs/reproduction.md).

#include "core/feed_controller.hpp"
#include "core/pi_feed_controller.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::sim {

struct ReactionBoundConfig {
  core::PiFeedControllerConfig pi;  ///< regulation between depth changes
  double trigger_pct = 1.0;         ///< react when the force is this far above the reference (2 N rms noise: no false trigger)
  double settle_band_pct = 5.0;     ///< "settled": |e| within this band ...
  double arm_time_s = 0.5;          ///< ... for this long
  double min_override_pct = 10.0;   ///< the command at a trigger
};

/// The floor device for a scenario: its PI gains, settle band and override minimum.
[[nodiscard]] ReactionBoundConfig reaction_bound_config(const Scenario& scenario);

class ReactionBoundController final : public core::FeedController {
 public:
  /// Throws std::invalid_argument for a bad PI config or a non-positive band or time.
  explicit ReactionBoundController(const ReactionBoundConfig& config);

  [[nodiscard]] std::string_view name() const noexcept override { return "floor"; }
  void reset(double override_pct) noexcept override;
  [[nodiscard]] core::FeedControlOutput step(const core::FeedControlInput& in) noexcept override;

  /// Triggers since construction (one per step-up caught while armed).
  [[nodiscard]] int triggers() const noexcept { return triggers_; }

 private:
  ReactionBoundConfig config_;
  core::PiFeedController pi_;
  double settled_s_ = 0.0;
  bool armed_ = false;
  bool holding_ = false;
  int triggers_ = 0;
};

}  // namespace cncfnn::sim
