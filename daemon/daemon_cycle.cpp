#include "daemon/daemon_cycle.hpp"

#include "hal/monotonic_clock.hpp"

namespace cncfnn::daemon {

DaemonCycle::DaemonCycle(const DaemonConfig& config, const CycleWiring& wiring)
    : wiring_(wiring),
      cycle_(config.cycle, wiring.controller, wiring.fnn),
      hal_(cycle_, wiring.force, wiring.cnc),
      snapshot_period_ns_(static_cast<std::int64_t>(config.telemetry.model_period_s * 1e9)) {}

void DaemonCycle::emit_events(const control::CycleOutput& out) noexcept {
  for (std::uint32_t bits = out.supervisor.new_events; bits != 0; bits &= bits - 1) {
    const std::uint32_t flag = bits & (~bits + 1);
    EventRecord e;
    e.t_ns = out.record.t_ns;
    e.cycle = out.record.cycle;
    e.flag = flag;
    e.count = cycle_.supervisor().event_count(flag);
    e.mode = out.record.mode;
    e.force_n = out.record.force_n;
    e.override_cmd_pct = out.supervisor.override_pct;
    e.feed_hold = out.supervisor.feed_hold;
    (void)wiring_.events.try_push(e);  // full queue: the count in the next event still tells
  }
}

void DaemonCycle::maybe_snapshot(std::int64_t now_ns) noexcept {
  if (wiring_.mailbox == nullptr || wiring_.fnn == nullptr || now_ns < next_snapshot_ns_) return;
  ModelSnapshot* slot = wiring_.mailbox->try_begin_write();
  if (slot == nullptr) return;  // service side still busy with the last one: try next cycle
  // The slot was sized from this model: equal sizes, so Eigen copies
  // without allocating (counted in tests/daemon/daemon_cycle_alloc_test.cpp).
  fill_snapshot(*wiring_.fnn, now_ns, model_generation_, *slot);
  wiring_.mailbox->publish();
  next_snapshot_ns_ = now_ns + snapshot_period_ns_;
}

void DaemonCycle::maybe_adopt_model(std::int64_t now_ns) noexcept {
  if (wiring_.exchange == nullptr || wiring_.fnn == nullptr) return;
  const ModelSnapshot* next = wiring_.exchange->try_take();
  if (next == nullptr) return;
  fill_snapshot(*wiring_.fnn, now_ns, model_generation_, wiring_.exchange->outgoing_slot());
  const bool adopted = wiring_.fnn->adopt_model(next->params, next->we_initial, next->learner, next->covariance);
  if (adopted) {
    ++model_generation_;
    next_snapshot_ns_ = now_ns;  // the new model on LCM at once
  }
  wiring_.exchange->taken(adopted);
}

void DaemonCycle::maybe_health(const CycleContext& ctx) noexcept {
  if (wiring_.health == nullptr || ctx.wake.now_ns < next_health_ns_) return;
  HealthRecord h;
  h.t_ns = ctx.wake.now_ns;
  h.cycles = ctx.cycle + 1;
  h.overruns = ctx.overruns;
  const control::CycleCounters& c = cycle_.counters();
  h.controller_steps = c.controller_steps.load(std::memory_order_relaxed);
  h.checkpoints = c.checkpoints.load(std::memory_order_relaxed);
  h.reverts = c.reverts.load(std::memory_order_relaxed);
  h.force = wiring_.force.link_counters();
  h.cnc = wiring_.cnc.link_counters();
  (void)wiring_.health->try_push(h);  // full: the next copy carries the totals anyway
  next_health_ns_ = ctx.wake.now_ns + kHealthPeriodNs;
}

bool DaemonCycle::run_cycle(const CycleContext& ctx) noexcept {
  const std::int64_t now = ctx.wake.now_ns;
  if (wiring_.requests != nullptr) {
    for (control::OperatorRequest req; wiring_.requests->try_pop(req);) (void)cycle_.apply(req);
  }
  maybe_adopt_model(now);
  const control::CycleOutput& out =
      hal_.run({now, ctx.wake.dt_ns, ctx.cycle}, {ctx.stopping, ctx.hard_stop});
  emit_events(out);
  maybe_snapshot(now);
  maybe_health(ctx);
  TelemetryRecord r = out.record;
  r.wake_latency_ns = ctx.wake.latency_ns;
  r.overruns = ctx.overruns;
  r.compute_ns = hal::monotonic_ns() - now;
  (void)wiring_.telemetry.try_push(r);  // full queue: counted as a drop by the channel
  return !out.safe;
}

}  // namespace cncfnn::daemon
