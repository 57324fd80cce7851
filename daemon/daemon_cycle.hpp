#pragma once
// The real-time work of one loop period, in this order:
//   CNC read -> force read -> condition -> supervise (assess) -> controller
//   step (at its own period, with online learning) -> supervise (command:
//   clamp, slew, 1 %) -> shutdown ramp if stopping -> CNC write ->
//   telemetry and event records into lock-free queues -> model snapshot.
// Everything is sized at construction; run_cycle() allocates nothing, takes
// no lock, does no I/O and does not throw.

#include <cstdint>
#include <limits>

#include "core/feed_controller.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/force_conditioner.hpp"
#include "core/safety_supervisor.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/rt_loop.hpp"
#include "daemon/spsc_channel.hpp"
#include "daemon/telemetry_record.hpp"
#include "core/tooth_peak_tracker.hpp"
#include "hal/cnc_interface.hpp"
#include "hal/force_source.hpp"

namespace cncfnn::daemon {

struct CycleWiring {
  hal::ForceSource& force;
  hal::CncInterface& cnc;
  core::FeedController& controller;
  core::FnnFeedController* fnn;  ///< same object as `controller` when it is an FNN, else null
  SpscChannel<TelemetryRecord>& telemetry;
  SpscChannel<EventRecord>& events;
  ModelMailbox* mailbox;         ///< null when the controller has no model
};

/// Real-time counters the service thread may read at any time.
struct CycleCounters {
  std::atomic<std::uint64_t> reverts{0};
  std::atomic<std::uint64_t> checkpoints{0};
  std::atomic<std::uint64_t> controller_steps{0};
  std::atomic<bool> safe{false};  ///< shutdown reached its safe state
};

class DaemonCycle final : public RtCycle {
 public:
  /// Throws std::invalid_argument on inconsistent settings.
  DaemonCycle(const DaemonConfig& config, const CycleWiring& wiring);

  bool run_cycle(const CycleContext& ctx) noexcept override;

  [[nodiscard]] const CycleCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const core::SafetySupervisor& supervisor() const noexcept { return supervisor_; }

 private:
  struct BlockStats {
    double raw_newest_n = 0.0;
    double raw_min_n = 0.0;
    double raw_max_n = 0.0;
  };
  BlockStats condition(const hal::ForceBlock& block) noexcept;
  void emit_events(const core::SupervisorCommand& cmd, const CycleContext& ctx) noexcept;
  bool shutdown_step(hal::OverrideCommand& out, const core::SupervisorCommand& cmd, double dt_s,
                     bool hard_stop) noexcept;
  void maybe_checkpoint(const core::SupervisorCommand& cmd, double dt_s) noexcept;
  void maybe_snapshot(std::int64_t now_ns) noexcept;

  DaemonConfig config_;
  CycleWiring wiring_;
  core::ForceConditioner conditioner_;
  core::ToothPeakTracker tooth_peaks_;  // one peak per tooth period, for breakage detection
  bool tooth_done_ = false;       // a tooth period completed in this block
  core::SafetySupervisor supervisor_;
  CycleCounters counters_;

  hal::ForceBlock block_{};
  hal::CncState cnc_state_{};
  core::FeedControlOutput held_out_{};
  std::int64_t last_sample_ns_ = -1;  // stamp of the newest sample conditioned so far
  std::int64_t sample_gap_ns_;       // samples further apart than this are a gap for the tooth tracker
  std::uint32_t cnc_write_causes_ = core::kSensorCauseNone;  // last write's, seen by the next assess
  double prev_raw_newest_n_ = std::numeric_limits<double>::quiet_NaN();  // last sample of the previous block
  double controller_period_s_;
  double controller_due_s_ = 0.0;
  double healthy_s_ = 0.0;
  std::int64_t snapshot_period_ns_;
  std::int64_t next_snapshot_ns_ = 0;
  // Shutdown.
  bool stopping_ = false;
  double stop_override_pct_ = 0.0;
  double stop_hold_s_ = 0.0;
};

/// Maps HAL fault bits to the supervisor's sensor causes.
[[nodiscard]] std::uint32_t sensor_causes_from_hal(std::uint32_t hal_flags) noexcept;

/// Maps the status of a CNC read or write to the supervisor's causes: a link
/// that is stale, reports bad frames, or no longer takes our override
/// (kStale, kFault) is a fault like a bad sensor (hold, ramp to FMIN, feed
/// hold). kNotActive is none: the CNC runs on its panel, nothing to hold.
[[nodiscard]] std::uint32_t cnc_causes_from_hal(hal::Status status) noexcept;

}  // namespace cncfnn::daemon
