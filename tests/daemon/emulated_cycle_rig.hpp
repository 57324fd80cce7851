#pragma once
// The daemon's real-time cycle wired as cncfnnd wires it on the embedded
// simulation (emulated PCL-818HG chain, simulated FANUC), with an FNN
// controller, its model mailbox and the two telemetry queues. For tests that
// drive DaemonCycle directly.

#include "core/fnn_feed_controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/daemon_cycle.hpp"
#include "daemon/model_exchange.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/backend_factory.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::test {

struct EmulatedCycleRig {
  explicit EmulatedCycleRig(const daemon::DaemonConfig& cfg, double restart_pause_s = 1.0)
      : hw(make_hw(restart_pause_s)),
        fnn(cfg.cycle.controller.fnn),
        mailbox(snapshot_like(fnn)),
        exchange(snapshot_like(fnn)),
        telemetry(8192),
        events(1024),
        requests(16),
        cycle(cfg, daemon::CycleWiring{*hw.force, *hw.cnc, fnn, &fnn, telemetry, events, &mailbox, nullptr,
                                       &requests, &exchange}) {
    hw.force->activate();
    hw.cnc->activate();
  }

  daemon::Backends hw;
  core::FnnFeedController fnn;
  daemon::ModelMailbox mailbox;
  daemon::ModelExchange exchange;  ///< a tool change's model, as daemon/tool_models.hpp offers it
  daemon::SpscChannel<daemon::TelemetryRecord> telemetry;
  daemon::SpscChannel<daemon::EventRecord> events;
  daemon::SpscChannel<control::OperatorRequest> requests;  ///< as from the control socket
  daemon::DaemonCycle cycle;

 private:
  static daemon::Backends make_hw(double restart_pause_s) {
    daemon::BackendConfig b;
    b.machine.machine = sim::default_scenario().machine;
    b.machine.restart_pause_s = restart_pause_s;
    return daemon::make_backends(b);
  }

 public:
  static daemon::ModelSnapshot snapshot_like(const core::FnnFeedController& fnn) {
    const core::FnnModel m = fnn.model();
    return daemon::ModelSnapshot{m.params, m.learner, m.covariance.at(0), m.we_initial, 0, 0};
  }
};

}  // namespace cncfnn::test
