#pragma once
// The service thread's duties while the real-time loop runs, one tick per
// millisecond: take signals (daemon/signal_policy.hpp), drain the telemetry
// and event queues to LCM and the log, publish model snapshots and save them
// (periodically and on SIGUSR1), let the backends do their non-real-time
// work, feed the systemd watchdog, write the 1 Hz status line and publish
// every counter once a second (cncfnn_lcm::health_t on CNCFNN_HEALTH).

#include <signal.h>
#include <spdlog/logger.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "control/operator_request.hpp"
#include "daemon/control_protocol.hpp"
#include "daemon/control_server.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/lcm_publisher.hpp"
#include "daemon/limitation_log.hpp"
#include "daemon/teach_in.hpp"
#include "daemon/tool_models.hpp"
#include "daemon/tool_table.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/rt_loop.hpp"
#include "daemon/sd_notifier.hpp"
#include "daemon/spsc_channel.hpp"
#include "daemon/telemetry_record.hpp"

namespace cncfnn::daemon {

struct ServiceWiring {
  SpscChannel<TelemetryRecord>& telemetry;
  SpscChannel<EventRecord>& events;
  SpscChannel<HealthRecord>& health;
  ModelMailbox* mailbox;                  ///< null: the controller has no model
  ToolModels* models;                     ///< with mailbox: which file each snapshot goes to, per-tool models
  LcmPublisher& lcm;
  SdNotifier& notifier;
  const RtLoop& loop;
  std::function<void()> backend_service;  ///< non-real-time work of the backends (may be empty)
  spdlog::logger& log;
  ControlServer* control = nullptr;                         ///< null: no control socket
  SpscChannel<control::OperatorRequest>* requests = nullptr;  ///< to the real-time cycle, with control
  control::ReferenceRange reference_range{};                ///< what `reference N` may set
  std::filesystem::path tools_file{};                       ///< the tool table (empty: none)
  ToolTable tools{};                                        ///< as loaded before the hardware
};

class ServiceLoop {
 public:
  ServiceLoop(const DaemonConfig& config, const ServiceWiring& wiring, std::int64_t now_ns);

  /// Waits up to 1 ms for a signal, then does the duties once.
  void tick();
  /// After the loop ended: publish the last records and the partial trace batch.
  void drain_after_stop();

  void request_stop() noexcept { stop_requested_ = true; }
  [[nodiscard]] bool stop_requested() const noexcept { return stop_requested_; }
  /// The signal that asked for the stop (0: none, e.g. the run time was over).
  [[nodiscard]] int stop_signal() const noexcept { return stop_signal_; }
  [[nodiscard]] std::uint64_t events_seen() const noexcept { return events_seen_; }

 private:
  void take_signal(int sig);
  void drain_events();
  void service_model(std::int64_t now);
  void log_status(std::int64_t now);
  void publish_health();
  std::string handle_control(std::string_view line);
  std::string request(control::OperatorRequest r, const char* done);
  /// Re-reads the config file; returns the reply ("ok ..." or "error ...").
  std::string reload(const char* why);
  std::string teach_in(ControlVerb verb);
  /// The active tool is the operator's (cncfnnctl tool T) or else the CNC's.
  void follow_tool(std::int32_t cnc_tool);
  /// Sends the tool's settings (its table entry over the config's) and offers
  /// its model; "" when it must wait (a model change in flight, a full queue).
  std::string select_tool(std::int32_t tool);
  /// The config's settings: what a tool without a table entry runs with.
  [[nodiscard]] ResolvedTool config_tool() const;
  [[nodiscard]] ToolLimits tool_limits() const;

  const DaemonConfig& config_;
  DaemonConfig running_;  // the config the loop runs: the start's plus accepted reloads (not the tool's or operator's values)
  ServiceWiring w_;
  sigset_t handled_;
  const char* controller_name_;
  std::int64_t next_status_ns_;
  std::int64_t next_model_ns_;
  std::int64_t next_save_ns_;
  int stop_signal_ = 0;
  bool stop_requested_ = false;
  bool save_now_ = false;
  TelemetryRecord last_{};
  LimitationLog limitations_;
  TeachIn teach_;
  ToolTable tools_;
  std::int32_t operator_tool_ = 0;  // 0: follow the CNC
  std::int32_t active_tool_ = 0;    // 0: unknown
  ResolvedTool active_;             // what the active tool runs with
  std::uint64_t records_ = 0;
  std::uint64_t events_seen_ = 0;
  std::uint64_t model_saves_ = 0;
  std::uint64_t model_save_failures_ = 0;
};

}  // namespace cncfnn::daemon
