// DaemonCycle on the embedded simulation, in simulated time, with late
// wake-ups: a 100 ms stall every 1001 cycles. After a stall the block holds
// only the newest samples (kMaxForceSamplesPerBlock); the cycle must time
// them by their own stamps and take the gap as a stale stretch for the
// tooth-peak tracker, not as a tooth whose peak collapsed (tool breakage).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "core/safety_supervisor.hpp"
#include "daemon/daemon_config.hpp"
#include "tests/daemon/emulated_cycle_rig.hpp"

namespace cncfnn::daemon {
namespace {

constexpr std::int64_t kPeriodNs = 1'000'000;
constexpr std::int64_t kStallNs = 100'000'000;
constexpr long kStallEvery = 1001;  // cycles
constexpr double kRunS = 90.0;      // the shipped program, repeated

TEST(DaemonCycleStall, LateWakeUpsAreNoToolBreakage) {
  const DaemonConfig cfg = load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml");
  test::EmulatedCycleRig rig(cfg, cfg.simulation.restart_pause_s);
  CycleContext ctx;
  ctx.wake.now_ns = 1'000'000'000;
  const std::int64_t end_ns = ctx.wake.now_ns + static_cast<std::int64_t>(kRunS * 1e9);
  long stalls = 0;
  long control_cycles = 0;
  long feed_hold_cycles = 0;
  std::uint64_t breakages = 0;
  for (long i = 0; ctx.wake.now_ns < end_ns; ++i, ++ctx.cycle) {
    const std::int64_t dt = i > 0 && i % kStallEvery == 0 ? kStallNs : kPeriodNs;
    stalls += dt == kStallNs ? 1 : 0;
    ctx.wake.dt_ns = dt;
    ctx.wake.now_ns += dt;
    ctx.wake.deadline_ns = ctx.wake.now_ns - (dt - kPeriodNs);
    (void)rig.cycle.run_cycle(ctx);
    TelemetryRecord r;
    while (rig.telemetry.try_pop(r)) {
      control_cycles += r.mode == static_cast<std::uint8_t>(core::SupervisorMode::kControl) ? 1 : 0;
      feed_hold_cycles += r.feed_hold ? 1 : 0;
    }
    EventRecord e;
    while (rig.events.try_pop(e)) {
      if (e.flag == core::kSupFlagToolBreakage) {
        ++breakages;
        ADD_FAILURE() << "tool_breakage at " << static_cast<double>(e.t_ns - 1'000'000'000) * 1e-9 << " s, cycle "
                      << e.cycle;
      }
    }
    if (rig.mailbox.try_read()) rig.mailbox.release();
    if (i % 10 == 0) rig.hw.machine->service();
  }
  EXPECT_GE(stalls, 80);                // the stalls did happen, in every phase of the program
  EXPECT_GT(control_cycles, 30'000);    // and the tool was cutting under control meanwhile
  EXPECT_EQ(breakages, 0u);
  EXPECT_EQ(feed_hold_cycles, 0);
}

}  // namespace
}  // namespace cncfnn::daemon
