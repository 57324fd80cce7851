#pragma once
// Everything cncfnnd reads from its config file, as plain structs with the
// defaults and units in one place (the member initialisers; the schema in
// daemon_config.cpp gives each key its range, unit and one-line doc). Loaded
// once at start-up, before any hardware is touched; the loader rejects
// unknown, mistyped and out-of-range keys with file, line, key, value and
// allowed range; a missing key takes its default.

#include <cstdint>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "control/control_cycle_config.hpp"
#include "daemon/rt_setup.hpp"
#include "sim/emulated_force_source.hpp"
#include "hal/comedi_config.hpp"
#include "hal/linuxcnc_config.hpp"
#include "hal/socketcan_config.hpp"

namespace cncfnn::daemon {

enum class ForceBackend : std::uint8_t { kEmulated, kSocketCan, kLinuxCnc, kComedi };
enum class CncBackend : std::uint8_t { kSimFanuc, kSocketCan, kLinuxCnc };
struct HalConfig {
  ForceBackend force_source = ForceBackend::kEmulated;
  CncBackend cnc = CncBackend::kSimFanuc;
  hal::SocketCanConfig can;  ///< used by the socketcan backends
  hal::LinuxCncConfig linuxcnc;  ///< used by the linuxcnc CNC backend and force source (docs/linuxcnc.md)
  hal::ComediConfig comedi;  ///< used by the comedi force source (docs/hardware.md)
};

/// The embedded machine behind the `emulated` and `sim_fanuc` backends.
struct SimulationConfig {
  std::string scenario = "default";  ///< "default" (sim::default_scenario) or a scenario file; relative: to the config file
  std::uint64_t seed = 1;
  bool repeat = true;          ///< start the program again when it completes
  double restart_pause_s = 0.5;
  sim::EmulatedForceConfig injection;  ///< timed sensor faults of the emulated backend
};

/// Records per trace message: 10 status records (123 bytes each without their
/// type hash) and the batch header stay under one 1400-byte UDP datagram
/// (tests/daemon/lcm_publisher_test.cpp checks the encoded size).
inline constexpr std::uint32_t kMaxTraceBatch = 10;

struct TelemetryConfig {
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string status_channel = "CNCFNN_STATUS";
  std::string event_channel = "CNCFNN_EVENT";
  std::string model_channel = "CNCFNN_MODEL";
  std::string trace_channel = "CNCFNN_TRACE";
  std::string health_channel = "CNCFNN_HEALTH";  ///< every counter, once a second (cncfnn_lcm::health_t)
  std::uint32_t status_decimation = 20;  ///< status every n-th cycle (lcm-spy); the trace has every cycle
  std::uint32_t trace_batch = 10;        ///< cycles per trace message (one datagram)
  double model_period_s = 1.0;
  std::uint32_t queue_capacity = 8192;
};

struct StateConfig {
  std::string directory = "/var/lib/cncfnn";
  std::string model_file = "model.txt";
  double save_period_s = 60.0;  ///< periodic atomic save while running
};

/// The local control socket (docs/control.md; cncfnnctl).
struct ControlSocketConfig {
  bool enabled = true;
  std::string path = "auto";  ///< auto: $RUNTIME_DIRECTORY/control.sock, else <state directory>/control.sock
};

/// Teach-in (docs/control.md): the reference from a cut at the programmed feed.
struct TeachInConfig {
  double fraction = 1.0;   ///< of the largest tooth-peak force of the cut
  double min_cut_s = 1.0;  ///< of cut at 100 % needed for a result
};

struct DaemonConfig {
  std::string source_file;  ///< where it was loaded from
  /// Sections loop, conditioning, controller, supervisor, shutdown: the same
  /// schema as a scenario's (control/control_cycle_schema.hpp).
  control::ControlCycleConfig cycle;
  RtSettings rt;
  HalConfig hal;
  SimulationConfig simulation;
  TelemetryConfig telemetry;
  StateConfig state;
  ControlSocketConfig control_socket;
  TeachInConfig teach_in;
  std::string log_level = "info";
};

/// Loads and validates; throws config::ConfigError with every problem found.
/// A missing key or section takes its default (the member initialisers above
/// and in control/control_cycle_config.hpp); an unknown key is an error.
[[nodiscard]] DaemonConfig load_daemon_config(const std::string& path);
[[nodiscard]] DaemonConfig load_daemon_config_from_string(const std::string& text, const std::string& name);

/// The whole effective config as YAML (every key, with its default where the
/// file set none); load_daemon_config_from_string reads it back equal.
[[nodiscard]] std::string daemon_config_to_yaml(const DaemonConfig& c);
/// Every key with its default, allowed values, unit and meaning (the docs' table).
[[nodiscard]] std::vector<config::SchemaRow> daemon_config_rows();
[[nodiscard]] std::string daemon_config_markdown();

}  // namespace cncfnn::daemon
