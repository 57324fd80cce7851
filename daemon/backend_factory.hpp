#pragma once
// The one place a backend is chosen: a closed set of driver configs (a
// std::variant per side, picked by the `hal.force_source` / `hal.cnc` config
// keys), no runtime plugins. The SocketCAN backends slot in as further
// variant alternatives.

#include <memory>
#include <variant>

#include "hal/cnc_interface.hpp"
#include "sim/embedded_machine.hpp"
#include "sim/emulated_force_source.hpp"
#include "hal/force_source.hpp"
#include "hal/comedi_config.hpp"
#include "hal/linuxcnc_config.hpp"
#include "hal/socketcan_config.hpp"

namespace cncfnn::daemon {

/// `sim_fanuc` needs nothing beyond the embedded machine.
struct SimFanucConfig {};
/// `socketcan` on either side (docs/can-protocol.md).
struct SocketCanForceConfig {
  hal::SocketCanConfig can;
};
struct SocketCanCncConfig {
  hal::SocketCanConfig can;
};

/// `linuxcnc`: the daemon's HAL component in a running LinuxCNC (docs/linuxcnc.md).
struct LinuxCncCncConfig {
  hal::LinuxCncConfig linuxcnc;
};
/// `linuxcnc` force: input pins of the same component (one per daemon).
struct LinuxCncForceConfig {
  hal::LinuxCncConfig linuxcnc;
};

/// `comedi`: a DAQ card's analog inputs (docs/hardware.md).
struct ComediForceConfig {
  hal::ComediConfig comedi;
};

using ForceSourceConfig =
    std::variant<sim::EmulatedForceConfig, SocketCanForceConfig, LinuxCncForceConfig, ComediForceConfig>;
using CncConfig = std::variant<SimFanucConfig, SocketCanCncConfig, LinuxCncCncConfig>;

struct BackendConfig {
  ForceSourceConfig force = sim::EmulatedForceConfig{};
  CncConfig cnc = SimFanucConfig{};
  /// Used when either side is simulated (emulated / sim_fanuc).
  sim::EmbeddedMachineConfig machine;
};

/// Backends built and configured (configure() called), not yet active.
struct Backends {
  std::unique_ptr<sim::EmbeddedMachine> machine;  ///< null when both sides are real hardware
  std::unique_ptr<hal::ForceSource> force;
  std::unique_ptr<hal::CncInterface> cnc;
  const char* force_name = "";
  const char* cnc_name = "";
};

/// Throws std::invalid_argument / std::runtime_error naming the backend.
[[nodiscard]] Backends make_backends(const BackendConfig& config);

}  // namespace cncfnn::daemon
