#include "daemon/start_plan.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/config_error.hpp"
#include "config/yaml_reader.hpp"
#include "control/controller_factory.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::daemon {

namespace {

BackendConfig backend_config(const DaemonConfig& c) {
  BackendConfig b;
  if (c.hal.force_source == ForceBackend::kSocketCan) {
    b.force = SocketCanForceConfig{c.hal.can};
  } else if (c.hal.force_source == ForceBackend::kLinuxCnc) {
    b.force = LinuxCncForceConfig{c.hal.linuxcnc};
  } else if (c.hal.force_source == ForceBackend::kComedi) {
    b.force = ComediForceConfig{c.hal.comedi};
  } else {
    b.force = c.simulation.injection;
  }
  if (c.hal.cnc == CncBackend::kSocketCan) {
    b.cnc = SocketCanCncConfig{c.hal.can};
  } else if (c.hal.cnc == CncBackend::kLinuxCnc) {
    b.cnc = LinuxCncCncConfig{c.hal.linuxcnc};
  } else {
    b.cnc = SimFanucConfig{};
  }
  // No simulated side: no machine to load or match.
  if (c.hal.force_source != ForceBackend::kEmulated && c.hal.cnc != CncBackend::kSimFanuc) return b;
  const sim::Scenario scenario =
      c.simulation.scenario == "default" ? sim::default_scenario() : sim::load_scenario(c.simulation.scenario);
  b.machine.machine = scenario.machine;
  b.machine.seed = c.simulation.seed;
  b.machine.repeat = c.simulation.repeat;
  b.machine.restart_pause_s = c.simulation.restart_pause_s;
  // The conditioner's tooth period must be the machine's.
  const auto& m = scenario.machine;
  if (std::abs(m.spindle_rpm - c.cycle.conditioning.spindle_rpm) > 1e-9 || m.tool.teeth != c.cycle.conditioning.teeth) {
    throw config::ConfigError(std::vector<config::ConfigProblem>{config::ConfigProblem{
        c.source_file, 0, 0,
        "conditioning.spindle_rpm/teeth = " + config::format_number(c.cycle.conditioning.spindle_rpm) + "/" +
            std::to_string(c.cycle.conditioning.teeth) + ": must match the simulated machine (" +
            config::format_number(m.spindle_rpm) + " rpm, " + std::to_string(m.tool.teeth) + " teeth)"}});
  }
  return b;
}

}  // namespace

StartPlan plan_start(const DaemonConfig& config) {
  StartPlan p;
  p.backends = backend_config(config);
  try {
    const control::ControlCycleConfig& cycle = config.cycle;
    p.controller = control::make_controller(cycle.controller, cycle.supervisor);
  } catch (const std::invalid_argument& e) {  // a controller that refuses its settings is a config error
    throw config::ConfigError(std::vector<config::ConfigProblem>{
        config::ConfigProblem{config.source_file, 0, 0, std::string("controller: ") + e.what()}});
  }
  return p;
}

}  // namespace cncfnn::daemon
