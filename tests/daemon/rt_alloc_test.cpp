// Zero allocations and no lock on the real-time thread, counted over 10^5
// cycles through the real RtLoop (malloc/free/new interposed, pthread locks
// interposed: see alloc_lock_counter.cpp).
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "core/safety_supervisor.hpp"
#include "daemon/rt_loop.hpp"
#include "daemon/spsc_channel.hpp"
#include "daemon/telemetry_record.hpp"
#include "tests/daemon/alloc_lock_counter.hpp"
#include "tests/daemon/rt_counted_run.hpp"

namespace cncfnn::daemon {
namespace {

// Supervisor + telemetry channel, the model-independent part of a cycle.
class SupervisedTelemetryCycle : public RtCycle {
 public:
  SupervisedTelemetryCycle() : sup_(core::SafetySupervisorConfig{}), channel_(64) {}
  bool run_cycle(const CycleContext& ctx) noexcept override {
    core::SupervisorInput in;
    in.dt_s = 1e-3;
    in.cycle_running = true;
    in.fresh = ctx.cycle % 97 != 0;
    in.force_n = 600.0 + static_cast<double>(ctx.cycle % 300);
    in.raw_force_n = in.force_n;
    in.raw_spread_n = 10.0;
    (void)sup_.assess(in);
    core::FeedControlOutput ctrl;
    ctrl.override_pct = 90.0 + static_cast<double>(ctx.cycle % 50);
    const auto cmd = sup_.command(ctrl);
    TelemetryRecord r;
    r.cycle = ctx.cycle;
    r.override_cmd_pct = cmd.override_pct;
    (void)channel_.try_push(r);  // nobody drains: drops after 64, must not allocate
    return false;
  }
  const SpscChannel<TelemetryRecord>& channel() const { return channel_; }

 private:
  core::SafetySupervisor sup_;
  SpscChannel<TelemetryRecord> channel_;
};

TEST(RtAllocation, SupervisorAndTelemetryCycleAllocatesNothingAndTakesNoLockOver1e5Cycles) {
  SupervisedTelemetryCycle cycle;
  const auto result = test::run_counted(cycle, 100'000);
  EXPECT_EQ(result.cycles, 100'000u);
  EXPECT_EQ(result.allocations, 0u);
  EXPECT_EQ(result.locks, 0u);
  EXPECT_GT(cycle.channel().dropped(), 0u);  // the full-queue path was exercised
}

// The counters themselves must be able to fail.
class AllocatingCycle : public RtCycle {
 public:
  bool run_cycle(const CycleContext& ctx) noexcept override {
    if (ctx.cycle % 10 == 0) {
      std::vector<int> v(3);
      sink_ += v.size();
    }
    return false;
  }
  std::size_t sink_ = 0;
};

class LockingCycle : public RtCycle {
 public:
  bool run_cycle(const CycleContext&) noexcept override {
    const std::lock_guard<std::mutex> lock(m_);
    return false;
  }
  std::mutex m_;
};

TEST(RtAllocation, CounterDetectsAnAllocatingCycle) {
  AllocatingCycle cycle;
  const auto result = test::run_counted(cycle, 1000);
  EXPECT_GE(result.allocations, 100u);
}

TEST(RtAllocation, CounterDetectsALockingCycle) {
  LockingCycle cycle;
  const auto result = test::run_counted(cycle, 1000);
  EXPECT_GE(result.locks, 1000u);
}

}  // namespace
}  // namespace cncfnn::daemon
