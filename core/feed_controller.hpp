#pragma once
// The one interface every feed-rate controller implements (fnn, fuzzy, pi,
// constant, ...). The simulator and the daemon drive controllers only through
// it, so both run the same implementations.

#include <cstdint>
#include <string_view>

namespace cncfnn::core {

/// Where the combined-learning (CL) state machine is.
enum class LearningPhase : std::uint8_t {
  kFrozen = 0,     ///< no learning (not cutting, fault, or a controller that never learns)
  kEbp = 1,        ///< error back-propagation on C, sigma, wa, wf
  kSn = 2,         ///< similar-Newton (recursive least squares) on the consequents We
  kConverged = 3,  ///< E below eps_sn: parameters held until the error grows again
};

/// Bit flags a controller raises about its own step.
enum ControllerFlag : std::uint32_t {
  kControllerFlagNone = 0,
  kControllerFlagUpdateRejected = 1u << 0,  ///< a learning update gave NaN/inf and was discarded
  kControllerFlagRateLimited = 1u << 1,     ///< the joint stability bound scaled the rates down
  kControllerFlagBadInput = 1u << 2,        ///< NaN/inf input replaced by a safe value
  kControllerFlagParamClamped = 1u << 3,    ///< a parameter guard (width, order, gain) acted
};

/// One controller step's input. Units in the names; dt is explicit.
struct FeedControlInput {
  double force_n = 0.0;               ///< conditioned (controlled) cutting force
  double reference_n = 0.0;           ///< force set point
  double applied_override_pct = 100;  ///< override the CNC took after the supervisor, last step
  double dt_s = 0.0;                  ///< time since the previous controller step
  bool learning_allowed = false;      ///< false in air cuts, faults and feed hold
};

/// One controller step's output, before the safety supervisor clamps it.
struct FeedControlOutput {
  double override_pct = 100.0;  ///< requested feed-rate override
  LearningPhase phase = LearningPhase::kFrozen;
  double cost = 0.0;            ///< E of the learning signal this step (0 if none)
  std::uint32_t flags = kControllerFlagNone;
};

/// A feed-rate controller. step() is on the real-time path: noexcept, no
/// allocation, no I/O, no locks.
class FeedController {
 public:
  virtual ~FeedController() = default;
  /// Short stable name ("fnn", "fuzzy", "pi", "constant").
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  /// Bumpless restart from a known override (entry into a cut, after a fault).
  virtual void reset(double override_pct) noexcept = 0;
  [[nodiscard]] virtual FeedControlOutput step(const FeedControlInput& in) noexcept = 0;
};

}  // namespace cncfnn::core
