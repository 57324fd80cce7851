#include "control/control_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "control/hal_causes.hpp"

namespace cncfnn::control {

namespace {

constexpr double kNsToS = 1e-9;
constexpr double kDisabledOverridePct = 100.0;  // the programmed feed: the panel override alone acts

double tooth_period_s(const ConditioningSettings& c) {
  return core::ForceConditioner::tooth_period_s(c.spindle_rpm, c.teeth);
}

core::ForceConditionerConfig conditioner_config(const ControlCycleConfig& c) {
  core::ForceConditionerConfig f;
  f.mode = c.conditioning.mode;
  f.tooth_period_s = tooth_period_s(c.conditioning);
  f.lowpass_cutoff_hz = c.conditioning.lowpass_cutoff_hz;
  // A tooth period never holds more samples than its loop periods can deliver;
  // sized for a one-tooth cutter, the longest period a tool change may bring.
  const double longest_s = core::ForceConditioner::tooth_period_s(c.conditioning.spindle_rpm, 1);
  const double loops_per_tooth = longest_s / (static_cast<double>(c.loop_period_us) * 1e-6);
  f.max_window_samples =
      static_cast<int>(std::ceil(loops_per_tooth + 1.0)) * static_cast<int>(hal::kMaxForceSamplesPerBlock) + 8;
  return f;
}

void check(const ControlCycleConfig& c) {
  if (c.loop_period_us <= 0) throw std::invalid_argument("loop.period_us must be > 0");
  if (c.controller.period_us < c.loop_period_us) {
    throw std::invalid_argument("controller.period_us must be >= loop.period_us");
  }
}

}  // namespace

ControlCycle::ControlCycle(const ControlCycleConfig& config, core::FeedController& controller,
                           core::FnnFeedController* fnn)
    : config_((check(config), config)),
      controller_(controller),
      fnn_(fnn),
      conditioner_(conditioner_config(config)),
      tooth_peaks_(tooth_period_s(config.conditioning)),
      supervisor_(config.supervisor),
      sample_gap_ns_(std::max<std::int64_t>(static_cast<std::int64_t>(config.supervisor.stale_timeout_s * 1e9),
                                            config.loop_period_us * 1000)),
      controller_period_s_(static_cast<double>(config.controller.period_us) * 1e-6),
      reference_n_(config.controller.reference_n),
      teeth_(config.conditioning.teeth) {}

ControlCycle::BlockStats ControlCycle::condition(const hal::ForceBlock& block) noexcept {
  BlockStats st;
  if (block.count == 0) return st;  // nothing new: raw 0, no spread (the supervisor judges freshness)
  // The spread includes the previous block's newest sample: a block of one
  // sample (1 kHz CAN force frames at a 1 ms loop) must not read as flat.
  st.raw_min_n = std::isfinite(prev_raw_newest_n_) ? prev_raw_newest_n_ : std::numeric_limits<double>::infinity();
  st.raw_max_n = std::isfinite(prev_raw_newest_n_) ? prev_raw_newest_n_ : -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < block.count; ++i) {
    const hal::ForceSample& s = block.samples[i];
    const double r = std::hypot(s.fx_n, s.fy_n);  // NaN stays NaN: the supervisor sees it
    st.raw_newest_n = r;
    st.raw_min_n = std::min(st.raw_min_n, r);
    st.raw_max_n = std::max(st.raw_max_n, r);
    // Each sample at its own time: after a stall the block holds only the
    // newest samples, and spreading them over the loop's dt would stretch them.
    const bool gap = last_sample_ns_ < 0 || s.t_ns - last_sample_ns_ > sample_gap_ns_;
    const double dt =
        last_sample_ns_ < 0 ? 0.0 : static_cast<double>(std::max<std::int64_t>(0, s.t_ns - last_sample_ns_)) * kNsToS;
    last_sample_ns_ = std::max(last_sample_ns_, s.t_ns);
    conditioner_.add(s.fx_n, s.fy_n, dt);
    // Lost samples or a stall: the tooth spanning the gap has an unknown peak
    // (a stale stretch, not a broken tooth); a new tooth starts here.
    if (gap) tooth_peaks_.restart();
    tooth_done_ = tooth_peaks_.add(s.fx_n, s.fy_n, gap ? 0.0 : dt) || tooth_done_;
  }
  if (!std::isfinite(st.raw_newest_n)) {
    st.raw_min_n = st.raw_newest_n;
    st.raw_max_n = st.raw_newest_n;
  }
  prev_raw_newest_n_ = st.raw_newest_n;
  return st;
}

core::SupervisorInput ControlCycle::supervisor_input(const CycleInput& in, const BlockStats& raw,
                                                     double dt_s) noexcept {
  const hal::ForceBlock& block = *in.force;
  const hal::CncState& cnc = *in.cnc;
  core::SupervisorInput s;
  s.dt_s = dt_s;
  s.force_n = conditioner_.force_n();
  s.raw_force_n = raw.raw_newest_n;
  s.raw_spread_n = raw.raw_max_n - raw.raw_min_n;
  s.fresh = block.count > 0 && (in.force_status == hal::Status::kOk || in.force_status == hal::Status::kFault);
  s.sensor_causes = sensor_causes_from_hal(block.fault_flags) | force_status_causes(in.force_status);
  if (tooth_done_) {
    tooth_done_ = false;
    s.tooth_peak_valid = true;
    s.tooth_peak_n = tooth_peaks_.peak_n();
  }
  // A CNC link that is stale, reports bad frames or refused the last override
  // is a fault like a bad sensor: hold, ramp down, feed hold; never raise on a
  // state we cannot see or a command that did not arrive. Meanwhile the last
  // reported state stands (not "idle", whose FIDL could raise the override).
  s.sensor_causes |= cnc_causes_from_hal(in.cnc_status) | cnc_write_causes_;
  s.cycle_running = in.cnc_status != hal::Status::kNotActive && cnc.cycle_running;
  s.applied_override_pct = static_cast<double>(cnc.applied_override_pct);
  if (!s.fresh && !s.cycle_running) s.sensor_causes &= ~core::kSensorCauseStale;
  return s;
}

bool ControlCycle::step_controller(const core::SupervisorAssessment& a, const core::SupervisorInput& in,
                                   double dt_s) noexcept {
  const bool supervised = config_.supervision == Supervision::kSupervised;
  if (a.reset_controller && supervised) {
    controller_.reset(a.reset_override_pct);
    held_out_ = core::FeedControlOutput{};
    held_out_.override_pct = a.reset_override_pct;
    controller_due_s_ = 0.0;  // step at once
  }
  if (!a.run_controller && supervised) {
    controller_due_s_ = 0.0;
    return false;
  }
  if (!adaptive_) {  // off: ramp the request from the override in force to 100 %
    if (!disabled_ramping_) {
      disabled_ramping_ = true;
      disabled_request_pct_ = in.applied_override_pct;
    }
    const double step = config_.supervisor.slew_up_pct_per_s * dt_s;  // the gentler of the two slews
    disabled_request_pct_ += std::clamp(kDisabledOverridePct - disabled_request_pct_, -step, step);
    held_out_ = core::FeedControlOutput{};
    held_out_.override_pct = disabled_request_pct_;
    controller_due_s_ = 0.0;
    return false;
  }
  if (resume_pending_) {  // on again: bumpless, from what the CNC runs now
    resume_pending_ = false;
    controller_.reset(in.applied_override_pct);
    controller_due_s_ = 0.0;
  }
  controller_due_s_ -= dt_s;
  if (controller_due_s_ > 1e-6) return false;
  core::FeedControlInput ci;
  ci.force_n = in.force_n;
  ci.reference_n = reference_n_;
  ci.applied_override_pct = in.applied_override_pct;
  ci.dt_s = controller_period_s_ - controller_due_s_;
  ci.learning_allowed = a.learning_allowed && supervised;
  held_out_ = controller_.step(ci);
  controller_due_s_ += controller_period_s_;
  counters_.controller_steps.fetch_add(1, std::memory_order_relaxed);
  return true;
}

hal::OverrideCommand ControlCycle::pass_through(const core::SupervisorCommand& cmd) const noexcept {
  if (config_.supervision == Supervision::kSupervised) return {cmd.override_pct, cmd.feed_hold};
  // A CNC without adaptive control: the request as is, in the G012 range.
  return {static_cast<std::int32_t>(std::lround(std::clamp(held_out_.override_pct, 0.0, 254.0))), false};
}

bool ControlCycle::shutdown_step(hal::OverrideCommand& out, const core::SupervisorCommand& cmd,
                                 const hal::CncState& cnc, double dt_s, bool hard_stop) noexcept {
  if (!stopping_) {
    stopping_ = true;
    stop_override_pct_ = cmd.override_unquantised_pct;
    stop_hold_s_ = 0.0;
  }
  if (!cnc.cycle_running) return true;  // nothing is moving: already safe
  const double target = config_.shutdown.target_pct;
  if (hard_stop) {  // the stop bound is reached: no more ramp, feed hold now
    stop_override_pct_ = std::min(stop_override_pct_, target);
    out.override_pct = static_cast<std::int32_t>(std::lround(std::min(stop_override_pct_, cmd.override_unquantised_pct)));
    out.feed_hold = true;
    return cnc.feed_hold;
  }
  stop_override_pct_ = std::max(target, stop_override_pct_ - config_.shutdown.ramp_pct_per_s * dt_s);
  // Never above what the supervisor allows this cycle.
  const double pct = std::min(stop_override_pct_, cmd.override_unquantised_pct);
  out.override_pct = static_cast<std::int32_t>(std::lround(pct));
  if (stop_override_pct_ > target) return false;
  if (!config_.shutdown.feed_hold) {
    return cnc.applied_override_pct <= static_cast<std::int32_t>(std::lround(target));
  }
  out.feed_hold = true;
  stop_hold_s_ += dt_s;
  return cnc.feed_hold || stop_hold_s_ >= kShutdownHoldConfirmS;
}

void ControlCycle::maybe_checkpoint(const core::SupervisorCommand& cmd, double dt_s) noexcept {
  if (fnn_ == nullptr) return;
  constexpr std::uint32_t kTrouble = core::kSupFlagLearningDiverged | core::kSupFlagControllerInvalid;
  const bool settled = held_out_.phase == core::LearningPhase::kSn ||
                       held_out_.phase == core::LearningPhase::kConverged;
  if ((cmd.flags & kTrouble) != 0 || (held_out_.flags & core::kControllerFlagUpdateRejected) != 0) {
    healthy_s_ = 0.0;
    return;
  }
  if (cmd.mode != core::SupervisorMode::kControl || !settled) return;
  healthy_s_ += dt_s;
  if (healthy_s_ >= config_.controller.checkpoint_period_s) {
    fnn_->checkpoint();
    counters_.checkpoints.fetch_add(1, std::memory_order_relaxed);
    healthy_s_ = 0.0;
  }
}

CycleRecord ControlCycle::record(const CycleInput& in, const core::SupervisorInput& sin,
                                 const core::SupervisorAssessment& a, const core::SupervisorCommand& cmd,
                                 const hal::OverrideCommand& out) const noexcept {
  const hal::CncState& cnc = *in.cnc;
  CycleRecord r;
  r.t_ns = in.timing.now_ns;
  r.cycle = in.timing.cycle;
  r.force_raw_n = sin.raw_force_n;
  r.force_n = sin.force_n;
  r.reference_n = reference_n_;
  r.override_request_pct = held_out_.override_pct;
  r.override_cmd_pct = out.override_pct;
  r.override_applied_pct = cnc.applied_override_pct;
  r.feed_mm_per_min = cnc.actual_feed_mm_per_min;
  r.programmed_feed_mm_per_min = cnc.programmed_feed_mm_per_min;
  r.cost = a.run_controller ? held_out_.cost : 0.0;  // E only means something while controlling
  r.supervisor_flags = cmd.flags;
  r.sensor_faults = in.force->fault_flags;
  r.controller_flags = held_out_.flags;
  r.samples = static_cast<std::uint16_t>(in.force->count);
  r.phase = static_cast<std::uint8_t>(a.learning_allowed && adaptive_ ? held_out_.phase : core::LearningPhase::kFrozen);
  r.mode = static_cast<std::uint8_t>(cmd.mode);
  r.feed_hold = out.feed_hold;
  r.cycle_running = sin.cycle_running;
  r.learning = a.learning_allowed && adaptive_;
  r.adaptive = adaptive_;
  r.tool_number = cnc.tool_number;
  return r;
}

CycleOutput ControlCycle::step(const CycleInput& in) noexcept {
  const double dt_s = static_cast<double>(in.timing.dt_ns) * kNsToS;
  const BlockStats raw = condition(*in.force);
  const core::SupervisorInput sin = supervisor_input(in, raw, dt_s);

  const core::SupervisorAssessment a = supervisor_.assess(sin);
  CycleOutput o;
  o.stepped = step_controller(a, sin, dt_s);
  // Learning flags and cost count once per controller step, not per cycle.
  core::FeedControlOutput to_supervisor = held_out_;
  if (!o.stepped) to_supervisor.flags = core::kControllerFlagNone;
  o.supervisor = supervisor_.command(to_supervisor);
  if (o.supervisor.revert_model && fnn_ != nullptr) {
    fnn_->restore_checkpoint();
    counters_.reverts.fetch_add(1, std::memory_order_relaxed);
  }
  if (a.learning_allowed && adaptive_) maybe_checkpoint(o.supervisor, dt_s);

  o.command = pass_through(o.supervisor);
  if (in.stop.stopping) {
    o.safe = shutdown_step(o.command, o.supervisor, *in.cnc, dt_s, in.stop.hard_stop);
    o.command.feed_hold = o.command.feed_hold || o.supervisor.feed_hold;
  }
  o.record = record(in, sin, a, o.supervisor, o.command);
  o.raw_max_n = in.force->count > 0 ? raw.raw_max_n : 0.0;
  if (o.safe) counters_.safe.store(true, std::memory_order_release);
  return o;
}

void ControlCycle::note_write(hal::Status status) noexcept { cnc_write_causes_ = cnc_causes_from_hal(status); }

bool ControlCycle::apply(const OperatorRequest& request) noexcept {
  switch (request.kind) {
    case OperatorRequestKind::kEnable:
      if (!adaptive_) resume_pending_ = true;
      adaptive_ = true;
      return true;
    case OperatorRequestKind::kDisable:
      if (adaptive_) disabled_ramping_ = false;
      adaptive_ = false;
      resume_pending_ = false;
      return true;
    case OperatorRequestKind::kReference:
      if (!std::isfinite(request.value) || !reference_range(config_).contains(request.value)) return false;
      reference_n_ = request.value;
      return true;
    case OperatorRequestKind::kTool:
      return apply_tool(request.tool);
  }
  return false;
}

bool ControlCycle::apply_tool(const ToolSettings& t) noexcept {
  const bool valid = std::isfinite(t.reference_n) && reference_range(config_).contains(t.reference_n) &&
                     t.teeth >= 1 && t.teeth <= kMaxToolTeeth;
  if (!valid) return false;
  ConditioningSettings c = config_.conditioning;
  c.teeth = t.teeth;
  const double period_s = tooth_period_s(c);
  // The supervisor checks the range against the configured one; the rest cannot fail now.
  if (!supervisor_.set_override_range(t.override_min_pct, t.override_max_pct)) return false;
  if (t.teeth != teeth_) {
    (void)conditioner_.set_tooth_period_s(period_s);
    tooth_peaks_.set_period_s(period_s);
    tooth_done_ = false;
    teeth_ = t.teeth;
  }
  reference_n_ = t.reference_n;
  return true;
}

}  // namespace cncfnn::control
