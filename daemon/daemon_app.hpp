#pragma once
// cncfnnd as a whole: builds everything from the config (before any
// hardware is touched), runs the real-time loop and the service thread
// (telemetry, logging, systemd, persistence), and brings the cut to a safe
// state, within shutdown.timeout_s, on a stop signal (daemon/signal_policy.hpp).

#include <optional>
#include <string>

#include "daemon/daemon_config.hpp"

namespace cncfnn::daemon {

struct DaemonOptions {
  std::optional<std::string> state_dir;       ///< overrides state.directory
  std::optional<double> run_for_s;            ///< stop by itself (as on SIGTERM) after this long
  std::optional<std::string> latency_report;  ///< write the wake-up latency summary here at exit
};

/// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     ///< start-up failed (state directory, lock, backend, LCM, refused RT)
inline constexpr int kExitConfig = 2;      ///< invalid configuration
inline constexpr int kExitSaveFailed = 3;  ///< stopped (safe stop done) but the final model save failed

/// Runs until a stop signal (or run_for_s); returns the exit code. Call
/// block_handled_signals() and make_thread_normal() first, in main().
[[nodiscard]] int run_daemon(const DaemonConfig& config, const DaemonOptions& options);

}  // namespace cncfnn::daemon
