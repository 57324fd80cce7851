#pragma once
// One control cycle, the same object in the daemon and in the simulator:
//   force block -> conditioning (tooth peak or low-pass; per-tooth peaks for
//   breakage) -> supervisor (assess) -> controller step (at its own period,
//   learning online) -> supervisor (command: clamp, slew, 1 %) -> safe-stop
//   ramp if stopping -> override command, a telemetry record and the events
//   that started.
// It owns no thread, clock or I/O: the caller hands it the period's HAL data
// (control/hal_cycle.hpp reads and writes the backends). Everything is sized
// at construction; step() allocates nothing, takes no lock and does not throw.

#include <atomic>
#include <cstdint>
#include <limits>

#include "control/control_cycle_config.hpp"
#include "control/cycle_record.hpp"
#include "control/operator_request.hpp"
#include "core/feed_controller.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/force_conditioner.hpp"
#include "core/safety_supervisor.hpp"
#include "core/tooth_peak_tracker.hpp"
#include "hal/cnc_interface.hpp"
#include "hal/force_source.hpp"

namespace cncfnn::control {

/// When this cycle runs.
struct CycleTiming {
  std::int64_t now_ns = 0;  ///< the caller's monotonic time of this period
  std::int64_t dt_ns = 0;   ///< since the previous period
  std::uint64_t cycle = 0;  ///< 0 for the first
};

/// A stop the caller asked for.
struct StopRequest {
  bool stopping = false;   ///< bring the cut to a safe state (ramp, then feed hold)
  bool hard_stop = false;  ///< the stop bound is reached: feed hold at once
};

/// What the HAL delivered this period.
struct CycleInput {
  CycleTiming timing;
  const hal::ForceBlock* force = nullptr;  ///< required
  hal::Status force_status = hal::Status::kNotActive;
  const hal::CncState* cnc = nullptr;      ///< required: the last state read (stands while the link is bad)
  hal::Status cnc_status = hal::Status::kNotActive;
  StopRequest stop;
};

struct CycleOutput {
  hal::OverrideCommand command;  ///< to the CNC
  CycleRecord record;            ///< loop-timing fields left 0 for the caller
  core::SupervisorCommand supervisor;  ///< mode, flags, new_events (counts: ControlCycle::supervisor())
  double raw_max_n = 0.0;        ///< largest raw resultant of the block (peak-force figures)
  bool stepped = false;          ///< the controller stepped this cycle
  bool safe = false;             ///< the requested stop reached its safe state
};

/// Counters another thread may read at any time.
struct CycleCounters {
  std::atomic<std::uint64_t> reverts{0};
  std::atomic<std::uint64_t> checkpoints{0};
  std::atomic<std::uint64_t> controller_steps{0};
  std::atomic<bool> safe{false};  ///< a requested stop reached its safe state
};

class ControlCycle {
 public:
  /// `controller` (and `fnn`, the same object when it is an FNN, else null)
  /// must outlive the cycle. Throws std::invalid_argument on inconsistent settings.
  ControlCycle(const ControlCycleConfig& config, core::FeedController& controller, core::FnnFeedController* fnn);

  [[nodiscard]] CycleOutput step(const CycleInput& in) noexcept;
  /// The status of writing step()'s command to the CNC: a write that failed
  /// is a fault the next step's supervisor sees.
  void note_write(hal::Status status) noexcept;
  /// An operator's request, applied from the next step on; false (nothing
  /// changed) for a reference outside reference_range() or not finite, and
  /// for a tool whose FMIN..FMAX is not within the configured one or whose
  /// teeth are outside 1..kMaxToolTeeth (a tool is applied whole or not at all).
  /// Disabled, the controller does not step (no learning) and the request
  /// ramps from the override in force to 100 % at the rise slew limit
  /// (bumpless, no feed hold); the supervisor keeps every protection
  /// (overload, faults, FMIN..FMAX, its own slew).
  bool apply(const OperatorRequest& request) noexcept;
  [[nodiscard]] bool adaptive() const noexcept { return adaptive_; }
  [[nodiscard]] double reference_n() const noexcept { return reference_n_; }
  /// The cutter's teeth the conditioning runs with (the config's, or the tool's).
  [[nodiscard]] int teeth() const noexcept { return teeth_; }

  [[nodiscard]] const core::SafetySupervisor& supervisor() const noexcept { return supervisor_; }
  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }

 private:
  struct BlockStats {
    double raw_newest_n = 0.0;
    double raw_min_n = 0.0;
    double raw_max_n = 0.0;
  };
  BlockStats condition(const hal::ForceBlock& block) noexcept;
  core::SupervisorInput supervisor_input(const CycleInput& in, const BlockStats& raw, double dt_s) noexcept;
  bool step_controller(const core::SupervisorAssessment& a, const core::SupervisorInput& in, double dt_s) noexcept;
  hal::OverrideCommand pass_through(const core::SupervisorCommand& cmd) const noexcept;
  bool shutdown_step(hal::OverrideCommand& out, const core::SupervisorCommand& cmd, const hal::CncState& cnc,
                     double dt_s, bool hard_stop) noexcept;
  bool apply_tool(const ToolSettings& tool) noexcept;
  void maybe_checkpoint(const core::SupervisorCommand& cmd, double dt_s) noexcept;
  CycleRecord record(const CycleInput& in, const core::SupervisorInput& sin, const core::SupervisorAssessment& a,
                     const core::SupervisorCommand& cmd, const hal::OverrideCommand& out) const noexcept;

  ControlCycleConfig config_;
  core::FeedController& controller_;
  core::FnnFeedController* fnn_;
  core::ForceConditioner conditioner_;
  core::ToothPeakTracker tooth_peaks_;  // one peak per tooth period, for breakage detection
  bool tooth_done_ = false;             // a tooth period completed in this block
  core::SafetySupervisor supervisor_;
  CycleCounters counters_;

  core::FeedControlOutput held_out_{};
  std::int64_t last_sample_ns_ = -1;  // stamp of the newest sample conditioned so far
  std::int64_t sample_gap_ns_;        // samples further apart are a gap for the tooth tracker
  std::uint32_t cnc_write_causes_ = core::kSensorCauseNone;  // last write's, seen by the next assess
  double prev_raw_newest_n_ = std::numeric_limits<double>::quiet_NaN();  // last sample of the previous block
  double controller_period_s_;
  double controller_due_s_ = 0.0;
  double healthy_s_ = 0.0;
  // Operator.
  bool adaptive_ = true;
  bool resume_pending_ = false;  // enabled again: the controller restarts from the applied override
  bool disabled_ramping_ = false;
  double disabled_request_pct_ = 100.0;  // off: the request, ramping to 100 %
  double reference_n_;
  int teeth_;
  // Safe stop.
  bool stopping_ = false;
  double stop_override_pct_ = 0.0;
  double stop_hold_s_ = 0.0;
};

}  // namespace cncfnn::control
