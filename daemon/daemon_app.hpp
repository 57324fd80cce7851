#pragma once
// cncfnnd as a whole: builds everything from the config (before any
// hardware is touched), runs the real-time loop and the service thread
// (telemetry, logging, systemd, persistence), and brings the cut to a safe
// state on SIGTERM/SIGINT.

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
inline constexpr int kExitFailure = 1;  ///< start-up failed (backend, LCM, refused RT)
inline constexpr int kExitConfig = 2;   ///< invalid configuration

/// Blocks SIGTERM/SIGINT in the calling thread; call first in main(), before
/// any thread exists, so that only the service loop receives them.
void block_termination_signals();

/// Runs until SIGTERM/SIGINT (or run_for_s); returns the exit code.
[[nodiscard]] int run_daemon(const DaemonConfig& config, const DaemonOptions& options);

}  // namespace cncfnn::daemon
