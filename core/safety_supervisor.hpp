#pragma once
// Safety supervisor: the part of the loop that keeps the cut safe whatever
// the sensor or the learning does. Pure logic, no allocation, no I/O.
//
// Per cycle the loop calls assess() before the controller step (it decides
// the mode and whether learning is allowed) and command() after it (it turns
// the controller's request into the override that goes to the CNC: clamped,
// slew-limited, quantised to 1 %). The vocabulary follows Heidenhain's AFC:
// FMIN/FMAX (override clamps), FIDL (air-cut feed), FENT (entry feed), OVLD
// (overload reaction).

#include <array>
#include <cstdint>

#include "core/feed_controller.hpp"
#include "core/override_shaper.hpp"

namespace cncfnn::core {

/// What the supervisor does when the force stays above the overload limit.
enum class OverloadReaction : std::uint8_t {
  kCutOnly = 0,   ///< override cut to FMIN and held there while overloaded
  kFeedHold = 1,  ///< as kCutOnly, then feed hold once it persists
};

/// Sensor problems the caller has already seen (mapped from HAL fault bits).
enum SensorCause : std::uint32_t {
  kSensorCauseNone = 0,
  kSensorCauseStale = 1u << 0,         ///< the source reported no fresh data
  kSensorCauseNotFinite = 1u << 1,     ///< NaN or inf decoded
  kSensorCauseRail = 1u << 2,          ///< A/D at a rail
  kSensorCauseWrongChannel = 1u << 3,  ///< word from the wrong multiplexer channel
  kSensorCauseOther = 1u << 4,         ///< CRC, counter, range, bus, frame
};

/// Where the supervisor is. One value per cycle.
enum class SupervisorMode : std::uint8_t {
  kIdle = 0,          ///< no program running: override at FIDL, nothing learns
  kAirCut = 1,        ///< program running, tool not in the material: FIDL
  kEntry = 2,         ///< first entry_time_s of a cut: FENT
  kControl = 3,       ///< the controller commands (clamped to FMIN..FMAX)
  kOverload = 4,      ///< force above the limit: FMIN at once
  kSensorFault = 5,   ///< hold, then ramp to FMIN, then feed hold
  kFeedHold = 6,      ///< latched feed hold (overload, breakage) until the cycle ends
};

/// Conditions, one bit each; set while the condition is active. A rising edge
/// of a bit in kSupervisorEventMask is an event (counted).
enum SupervisorFlag : std::uint32_t {
  kSupFlagNone = 0,
  kSupFlagOverload = 1u << 0,
  kSupFlagOverloadFeedHold = 1u << 1,
  kSupFlagToolBreakage = 1u << 2,
  kSupFlagSensorStale = 1u << 3,
  kSupFlagSensorNotFinite = 1u << 4,
  kSupFlagSensorRail = 1u << 5,
  kSupFlagSensorWrongChannel = 1u << 6,
  kSupFlagSensorFlatline = 1u << 7,
  kSupFlagSensorRate = 1u << 8,
  kSupFlagSensorOther = 1u << 9,
  kSupFlagFaultHold = 1u << 10,      ///< sensor fault: override held
  kSupFlagFaultRamp = 1u << 11,      ///< sensor fault: ramping to FMIN
  kSupFlagFaultFeedHold = 1u << 12,  ///< sensor fault persisted: feed hold
  kSupFlagFaultRecovered = 1u << 13, ///< one cycle: the signal was good again long enough
  kSupFlagLearningDiverged = 1u << 14,  ///< one cycle: revert to the last good model
  kSupFlagControllerInvalid = 1u << 15, ///< controller gave a NaN/inf override
  kSupFlagClampedMin = 1u << 16,
  kSupFlagClampedMax = 1u << 17,
  kSupFlagSlewLimited = 1u << 18,
  kSupFlagSuspectHold = 1u << 19,    ///< stale or flat, not yet for the timeout: hold
};
inline constexpr std::size_t kSupervisorFlagCount = 20;
inline constexpr std::uint32_t kSupSensorFlags =
    kSupFlagSensorStale | kSupFlagSensorNotFinite | kSupFlagSensorRail |
    kSupFlagSensorWrongChannel | kSupFlagSensorFlatline | kSupFlagSensorRate |
    kSupFlagSensorOther;
/// Clamp, slew and pre-timeout hold are normal control activity, not events.
inline constexpr std::uint32_t kSupervisorEventMask =
    ~(kSupFlagClampedMin | kSupFlagClampedMax | kSupFlagSlewLimited | kSupFlagSuspectHold) &
    ((1u << kSupervisorFlagCount) - 1u);

/// Stable lower-case name of one flag bit ("overload", ...), "" if not one bit.
[[nodiscard]] const char* supervisor_flag_name(std::uint32_t flag) noexcept;
[[nodiscard]] const char* to_string(SupervisorMode mode) noexcept;

/// Every limit and time of the supervisor. Percent values are feed-rate override.
struct SafetySupervisorConfig {
  double override_min_pct = 40.0;     ///< FMIN
  double override_max_pct = 150.0;    ///< FMAX
  double idle_override_pct = 100.0;   ///< FIDL: air cut and no program
  double entry_override_pct = 80.0;   ///< FENT: first part of each cut
  double entry_time_s = 0.1;
  double slew_up_pct_per_s = 200.0;   ///< override rise limit
  double slew_down_pct_per_s = 10000.0;  ///< fall limit: fast, a lower feed is the safe side (the drive has its own decel limit)
  // Cut detection on the conditioned force, with hysteresis and debounce.
  double cut_on_force_n = 150.0;
  double cut_off_force_n = 75.0;
  double cut_debounce_s = 0.004;
  // Overload (AFC OVLD).
  double overload_force_n = 1500.0;
  double overload_release_force_n = 1200.0;
  double overload_persist_s = 0.05;
  OverloadReaction overload_reaction = OverloadReaction::kFeedHold;
  // Tool breakage on per-tooth peaks: a spike, or an isolated collapse (one low
  // tooth followed by a normal one: a steady decline is a tool exit, not a break).
  double breakage_spike_ratio = 2.5;
  double breakage_collapse_ratio = 0.3;
  double breakage_collapse_recover_ratio = 0.7;
  std::uint32_t breakage_min_teeth = 8;  ///< teeth of history before checks start
  double tooth_peak_smoothing = 0.1;     ///< EWMA weight of the newest tooth peak
  // Sensor plausibility.
  double stale_timeout_s = 0.005;
  double flatline_band_n = 0.05;   ///< raw spread below this for flatline_time_s; 0 = off
  double flatline_time_s = 0.05;
  double max_force_rate_n_per_s = 5.0e6;
  // Sensor fault reaction.
  double fault_hold_s = 0.02;
  double fault_ramp_pct_per_s = 200.0;
  double fault_feed_hold_s = 0.5;
  double fault_recover_s = 0.05;
  // Learning divergence.
  double diverge_cost_limit = 50.0;  ///< E above this for diverge_time_s while learning
  double diverge_time_s = 0.2;
  std::uint32_t diverge_rejects_limit = 20;  ///< rejected (NaN/inf) updates within diverge_time_s
};

/// What the loop knows before the controller step.
struct SupervisorInput {
  double dt_s = 0.0;
  double force_n = 0.0;          ///< conditioned force (what the controller sees)
  double raw_force_n = 0.0;      ///< newest raw resultant sample
  double raw_spread_n = 0.0;     ///< max - min of the raw resultant over this block
  bool fresh = false;            ///< at least one new sample this period
  std::uint32_t sensor_causes = kSensorCauseNone;  ///< SensorCause bits
  bool tooth_peak_valid = false; ///< a tooth period ended this cycle
  double tooth_peak_n = 0.0;
  bool cycle_running = false;
  double applied_override_pct = 100.0;
};

/// Decision before the controller step.
struct SupervisorAssessment {
  SupervisorMode mode = SupervisorMode::kIdle;
  bool learning_allowed = false;
  bool run_controller = false;     ///< step the controller this cycle
  bool reset_controller = false;   ///< bumpless reset to reset_override_pct first
  double reset_override_pct = 100.0;
};

/// The command for the CNC and what happened this cycle.
struct SupervisorCommand {
  std::int32_t override_pct = 100;  ///< quantised to 1 %
  double override_unquantised_pct = 100.0;
  bool feed_hold = false;
  bool revert_model = false;        ///< restore the last good model now
  SupervisorMode mode = SupervisorMode::kIdle;
  std::uint32_t flags = kSupFlagNone;       ///< active conditions
  std::uint32_t new_events = kSupFlagNone;  ///< rising edges this cycle (events)
};

class SafetySupervisor {
 public:
  /// Throws std::invalid_argument naming the field if the config is inconsistent.
  explicit SafetySupervisor(const SafetySupervisorConfig& cfg);

  /// Back to power-on state with the override at FIDL.
  void reset() noexcept;

  [[nodiscard]] SupervisorAssessment assess(const SupervisorInput& in) noexcept;
  /// `ctrl` is ignored unless assess() said run_controller.
  [[nodiscard]] SupervisorCommand command(const FeedControlOutput& ctrl) noexcept;

  /// A tool's own FMIN..FMAX (a tool change): the range the controller's
  /// request is clamped to from the next command on. It may only narrow the
  /// configured one (override_min_pct..override_max_pct); false (nothing
  /// changed) otherwise. Overload, faults and feed hold keep the configured
  /// FMIN, the lower and so safer floor.
  bool set_override_range(double min_pct, double max_pct) noexcept;
  [[nodiscard]] double override_min_pct() const noexcept { return limits_.min_pct; }
  [[nodiscard]] double override_max_pct() const noexcept { return limits_.max_pct; }

  /// Events seen since construction, per flag bit.
  [[nodiscard]] std::uint64_t event_count(std::uint32_t flag) const noexcept;
  [[nodiscard]] const SafetySupervisorConfig& config() const noexcept { return cfg_; }

 private:
  std::uint32_t check_sensor(const SupervisorInput& in) noexcept;
  void update_cut_state(const SupervisorInput& in) noexcept;
  void update_breakage(const SupervisorInput& in) noexcept;
  void update_divergence(const FeedControlOutput& ctrl) noexcept;
  /// Shape the override towards `target_pct` (core/override_shaper.hpp), flags noted.
  void shape(double target_pct, bool clamp) noexcept;
  void clear_cycle_latches() noexcept;

  SafetySupervisorConfig cfg_;

  // Cycle inputs kept between assess() and command().
  SupervisorInput in_{};
  SupervisorAssessment assessment_{};
  std::uint32_t flags_ = kSupFlagNone;       // built up during the cycle
  std::uint32_t prev_flags_ = kSupFlagNone;  // last cycle's, for edges

  OverrideShaperLimits limits_;  // FMIN..FMAX and the slew limits
  OverrideShaper shaper_;        // the continuous shaped override (state)
  // Cut detection.
  bool cutting_ = false;
  double cut_candidate_s_ = 0.0;
  double in_cut_s_ = 0.0;
  // Overload.
  bool overloaded_ = false;
  double overload_s_ = 0.0;
  // Latched feed hold until the program ends (overload, breakage).
  bool latched_hold_ = false;
  std::uint32_t latched_flags_ = kSupFlagNone;
  // Tooth peaks.
  double tooth_mean_n_ = 0.0;
  std::uint32_t teeth_seen_ = 0;
  bool collapse_pending_ = false;
  // Sensor plausibility and fault reaction.
  bool have_prev_raw_ = false;
  double prev_raw_n_ = 0.0;
  double stale_s_ = 0.0;
  double flat_s_ = 0.0;
  bool fault_ = false;
  double fault_s_ = 0.0;
  double good_s_ = 0.0;
  std::uint32_t fault_causes_ = kSupFlagNone;  // sticky while the fault lasts
  // Learning divergence.
  double cost_high_s_ = 0.0;
  double reject_window_s_ = 0.0;
  std::uint32_t rejects_in_window_ = 0;
  bool pending_reset_ = false;

  std::array<std::uint64_t, kSupervisorFlagCount> event_counts_{};
};

}  // namespace cncfnn::core
