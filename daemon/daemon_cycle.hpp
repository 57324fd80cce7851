#pragma once
// The daemon's real-time work of one loop period: the one control cycle
// (control/control_cycle.hpp) through the HAL backends, then the telemetry
// and event records into lock-free queues and the model snapshot into its
// mailbox. Everything is sized at construction; run_cycle() allocates
// nothing, takes no lock, does no I/O and does not throw.

#include "control/control_cycle.hpp"
#include "control/hal_cycle.hpp"
#include "core/feed_controller.hpp"
#include "core/fnn_feed_controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/model_exchange.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/rt_loop.hpp"
#include "daemon/spsc_channel.hpp"
#include "daemon/telemetry_record.hpp"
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
  SpscChannel<HealthRecord>* health = nullptr;  ///< once a second; null: not published
  SpscChannel<control::OperatorRequest>* requests = nullptr;  ///< from the control socket; null: none
  ModelExchange* exchange = nullptr;  ///< a tool change's model (with fnn); null: none
};

/// How often the loop copies its counters out (cncfnn_lcm::health_t).
inline constexpr std::int64_t kHealthPeriodNs = 1'000'000'000;

class DaemonCycle final : public RtCycle {
 public:
  /// Throws std::invalid_argument on inconsistent settings.
  DaemonCycle(const DaemonConfig& config, const CycleWiring& wiring);

  bool run_cycle(const CycleContext& ctx) noexcept override;

  [[nodiscard]] const control::CycleCounters& counters() const noexcept { return cycle_.counters(); }
  [[nodiscard]] const core::SafetySupervisor& supervisor() const noexcept { return cycle_.supervisor(); }

 private:
  void emit_events(const control::CycleOutput& out) noexcept;
  void maybe_snapshot(std::int64_t now_ns) noexcept;
  /// A tool change's model, offered by the service side: live from this cycle on.
  void maybe_adopt_model(std::int64_t now_ns) noexcept;
  void maybe_health(const CycleContext& ctx) noexcept;

  CycleWiring wiring_;
  control::ControlCycle cycle_;
  control::HalCycle hal_;
  std::int64_t snapshot_period_ns_;
  std::int64_t next_snapshot_ns_ = 0;
  std::int64_t next_health_ns_ = 0;
  std::uint64_t model_generation_ = 0;
};

}  // namespace cncfnn::daemon
