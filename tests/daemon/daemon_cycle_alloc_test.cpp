// The full real-time cycle (emulated PCL-818HG + simulated FANUC, tooth-peak
// conditioning, supervisor, FNN with online learning, telemetry, events,
// model snapshots) allocates nothing and takes no lock over 10^5 cycles,
// counted inside the real RtLoop thread while a service thread drains the
// queues, releases snapshots, builds spare machines and sends operator
// requests (adaptive off and on, a new reference) and tool changes (settings
// and a model swapped in through the ModelExchange) concurrently.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "control/controller_factory.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/mpc_force_controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/daemon_cycle.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/backend_factory.hpp"
#include "sim/scenario.hpp"
#include "tests/daemon/alloc_lock_counter.hpp"
#include "tests/daemon/emulated_cycle_rig.hpp"
#include "tests/daemon/rt_counted_run.hpp"

namespace cncfnn::daemon {
namespace {

// Replaces the wall clock by 1 ms steps, so 10^5 cycles are 100 s of cutting.
class SyntheticClock : public RtCycle {
 public:
  explicit SyntheticClock(RtCycle& inner) : inner_(inner) {}
  bool run_cycle(const CycleContext& ctx) noexcept override {
    CycleContext c = ctx;
    t_ns_ += 1'000'000;
    c.wake.now_ns = t_ns_;
    c.wake.deadline_ns = t_ns_;
    c.wake.dt_ns = 1'000'000;
    return inner_.run_cycle(c);
  }

 private:
  RtCycle& inner_;
  std::int64_t t_ns_ = 1'000'000'000;
};

class DaemonCycleAllocation : public ::testing::TestWithParam<core::MembershipKind> {};

TEST_P(DaemonCycleAllocation, FullCycleWithLearningAllocatesNothingAndTakesNoLockOver1e5Cycles) {
  DaemonConfig cfg = load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml");
  cfg.cycle.controller.fnn.membership = GetParam();  // FNN5: w23 learning, extrema refresh, bigger snapshots
  test::EmulatedCycleRig rig(cfg, 0.2);  // a short pause between programs: several runs in 100 s
  daemon::Backends& hw = rig.hw;
  ModelMailbox& mailbox = rig.mailbox;
  SpscChannel<TelemetryRecord>& telemetry = rig.telemetry;
  SpscChannel<EventRecord>& events = rig.events;
  DaemonCycle& cycle = rig.cycle;

  std::atomic<bool> stop{false};
  std::uint64_t records = 0;
  std::uint64_t snapshots = 0;
  std::uint64_t learning_records = 0;
  std::uint64_t disabled_records = 0;
  std::uint64_t tool_changes = 0;
  std::uint64_t second_tool_records = 0;
  // Two tools: the second's model is the default one, then each change
  // offers the model the last change gave back (ping-pong of two models).
  ModelSnapshot other_model = test::EmulatedCycleRig::snapshot_like(rig.fnn);
  std::thread service([&] {
    TelemetryRecord r;
    EventRecord e;
    std::uint64_t next_request = 20'000;
    std::uint64_t next_tool_change = 5'000;
    int k = 0;
    while (!stop.load()) {
      while (telemetry.try_pop(r)) {
        ++records;
        learning_records += r.learning ? 1 : 0;
        disabled_records += r.adaptive ? 0 : 1;
        second_tool_records += r.reference_n == 760.0 ? 1 : 0;
      }
      if (records >= next_tool_change && rig.exchange.state() == ModelExchange::kIdle) {  // a tool change
        const bool second = tool_changes % 2 == 0;
        const control::ToolSettings t = second ? control::ToolSettings{760.0, 50.0, 150.0, 3}
                                               : control::ToolSettings{750.0, 40.0, 150.0, 2};
        if (rig.requests.try_push({control::OperatorRequestKind::kTool, 0.0, t})) {
          ModelSnapshot* slot = rig.exchange.try_begin_offer();
          *slot = other_model;
          rig.exchange.offer();
          ++tool_changes;
          next_tool_change += 20'000;
        }
      }
      if (rig.exchange.state() == ModelExchange::kTaken) {
        other_model = rig.exchange.outgoing();  // the old tool's model (the daemon saves it)
        rig.exchange.release();
      }
      if (records >= next_request) {  // an operator at the control socket: off, reference, on
        const control::OperatorRequest reqs[] = {{control::OperatorRequestKind::kDisable, 0.0},
                                                 {control::OperatorRequestKind::kReference, 700.0 + k},
                                                 {control::OperatorRequestKind::kEnable, 0.0}};
        (void)rig.requests.try_push(reqs[k % 3]);
        next_request += k % 3 == 2 ? 20'000 : 1'000;  // off for about 2 s of every 22 s
        ++k;
      }
      while (events.try_pop(e)) {
      }
      if (mailbox.try_read() != nullptr) {
        ++snapshots;
        mailbox.release();
      }
      hw.machine->service();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  SyntheticClock clock(cycle);
  const auto result = test::run_counted(clock, 100'000);
  stop = true;
  service.join();

  EXPECT_EQ(result.cycles, 100'000u);
  EXPECT_EQ(result.allocations, 0u);
  EXPECT_EQ(result.locks, 0u);
  // The run really cut, learned, snapshotted and repeated the program.
  EXPECT_GT(learning_records, 10'000u);
  EXPECT_GT(cycle.counters().controller_steps.load(), 5'000u);
  EXPECT_GE(snapshots, 50u);
  EXPECT_GE(hw.machine->runs_completed(), 2u);
  EXPECT_GT(records, 50'000u);
  EXPECT_GT(disabled_records, 1'000u);  // the operator's requests reached the cycle
  EXPECT_GE(tool_changes, 4u);            // tool changes with a model swap each
  EXPECT_GT(second_tool_records, 10'000u);
  EXPECT_NE(rig.exchange.state(), ModelExchange::kRefused);
}

INSTANTIATE_TEST_SUITE_P(GaussianAndFnn5Terms, DaemonCycleAllocation,
                         ::testing::Values(core::MembershipKind::kGaussian, core::MembershipKind::kFnn5),
                         [](const auto& info) { return std::string(core::to_string(info.param)); });

// The model-predictive controller (controller.type: mpc) in the same cycle:
// its identifier and box-QP solve allocate nothing either.
TEST(DaemonCycleAllocation, FullCycleWithTheMpcControllerAllocatesNothingOver1e5Cycles) {
  DaemonConfig cfg = load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml");
  cfg.cycle.controller.kind = control::ControllerKind::kMpc;
  test::EmulatedCycleRig rig(cfg, 0.2);
  const std::unique_ptr<core::FeedController> mpc = control::make_controller(cfg.cycle.controller, cfg.cycle.supervisor);
  ASSERT_EQ(mpc->name(), "mpc");
  DaemonCycle cycle(cfg, CycleWiring{*rig.hw.force, *rig.hw.cnc, *mpc, nullptr, rig.telemetry, rig.events, nullptr});
  std::atomic<bool> stop{false};
  std::thread service([&] {
    TelemetryRecord r;
    EventRecord e;
    while (!stop.load()) {
      while (rig.telemetry.try_pop(r)) {
      }
      while (rig.events.try_pop(e)) {
      }
      rig.hw.machine->service();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  SyntheticClock clock(cycle);
  const auto result = test::run_counted(clock, 100'000);
  stop = true;
  service.join();
  EXPECT_EQ(result.cycles, 100'000u);
  EXPECT_EQ(result.allocations, 0u);
  EXPECT_EQ(result.locks, 0u);
  EXPECT_GT(cycle.counters().controller_steps.load(), 5'000u);
  EXPECT_GE(rig.hw.machine->runs_completed(), 2u);
  EXPECT_GT(static_cast<const core::MpcForceController&>(*mpc).identifier().samples_used(), 1000u);
}

}  // namespace
}  // namespace cncfnn::daemon
