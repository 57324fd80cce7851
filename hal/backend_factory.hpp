#pragma once
// The one place a backend is chosen: a closed set of driver configs (a
// std::variant per side, picked by the `hal.force_source` / `hal.cnc` config
// keys), no runtime plugins. The SocketCAN backends slot in as further
// variant alternatives.

#include <memory>
#include <variant>

#include "hal/cnc_interface.hpp"
#include "hal/embedded_machine.hpp"
#include "hal/emulated_force_source.hpp"
#include "hal/force_source.hpp"
#include "hal/socketcan_config.hpp"

namespace cncfnn::hal {

/// `sim_fanuc` needs nothing beyond the embedded machine.
struct SimFanucConfig {};
/// `socketcan` on either side (docs/can-protocol.md).
struct SocketCanForceConfig {
  SocketCanConfig can;
};
struct SocketCanCncConfig {
  SocketCanConfig can;
};

using ForceSourceConfig = std::variant<EmulatedForceConfig, SocketCanForceConfig>;
using CncConfig = std::variant<SimFanucConfig, SocketCanCncConfig>;

struct BackendConfig {
  ForceSourceConfig force = EmulatedForceConfig{};
  CncConfig cnc = SimFanucConfig{};
  /// Used when either side is simulated (emulated / sim_fanuc).
  EmbeddedMachineConfig machine;
};

/// Backends built and configured (configure() called), not yet active.
struct Backends {
  std::unique_ptr<EmbeddedMachine> machine;  ///< null when both sides are real hardware
  std::unique_ptr<ForceSource> force;
  std::unique_ptr<CncInterface> cnc;
  const char* force_name = "";
  const char* cnc_name = "";
};

/// Throws std::invalid_argument / std::runtime_error naming the backend.
[[nodiscard]] Backends make_backends(const BackendConfig& config);

}  // namespace cncfnn::hal
