#include "sim/closed_loop_runner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/constant_feed_controller.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/force_conditioner.hpp"
#include "core/pi_feed_controller.hpp"
#include "sim/ad_decoder.hpp"
#include "sim/machine_model.hpp"
#include "sim/run_metrics.hpp"
#include "sim/step_test.hpp"

namespace cncfnn::sim {

std::unique_ptr<core::FeedController> make_controller(const Scenario& scenario, ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kFnn: {
      core::FnnFeedControllerConfig c = scenario.fnn;
      c.learning = true;
      return std::make_unique<core::FnnFeedController>(c);
    }
    case ControllerKind::kFuzzy: {
      core::FnnFeedControllerConfig c = scenario.fnn;
      c.learning = false;
      return std::make_unique<core::FnnFeedController>(c);
    }
    case ControllerKind::kPi:
      return std::make_unique<core::PiFeedController>(scenario.pi);
    case ControllerKind::kConstant:
      return std::make_unique<core::ConstantFeedController>(scenario.constant);
    case ControllerKind::kPiGpm:  // runs the scenario's step test first
      return std::make_unique<core::PiFeedController>(tune_gpm_pi(scenario).tuning.config);
  }
  return nullptr;
}

ClosedLoopRunner::ClosedLoopRunner(const Scenario& scenario, core::FeedController& controller)
    : scenario_(scenario), controller_(controller) {}

namespace {

// The safety supervisor's share of the loop in the simulator: clamp, slew
// limit, 1 % quantisation; non-finite requests hold the last command.
struct Supervisor {
  double min_pct;
  double max_pct;
  double max_step_pct;
  double last_pct;
  std::uint32_t flags = 0;

  int apply(double request_pct) {
    flags = 0;
    double u = std::isfinite(request_pct) ? request_pct : last_pct;
    const double clamped = std::clamp(u, min_pct, max_pct);
    if (clamped != u) flags |= kRunFlagClamped;
    u = clamped;
    const double limited = std::clamp(u, last_pct - max_step_pct, last_pct + max_step_pct);
    if (limited != u) flags |= kRunFlagSlewLimited;
    last_pct = limited;
    return static_cast<int>(std::lround(limited));
  }
};

}  // namespace

RunSummary ClosedLoopRunner::run(const TraceSink& trace, const Progress& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Scenario& s = scenario_;
  const ControlSettings& c = s.control;
  MachineModel machine(s.machine, s.seed);
  const double scan_dt_s = static_cast<double>(machine.scan_period_ns()) * 1e-9;

  const AdDecoderConfig dec = machine.decoder_config();

  const double tooth_period_s = core::ForceConditioner::tooth_period_s(s.machine.spindle_rpm, s.machine.tool.teeth);
  core::ForceConditioner conditioner(
      {c.conditioning, tooth_period_s, c.lowpass_cutoff_hz,
       static_cast<int>(std::ceil(tooth_period_s * s.machine.adc.scan_rate_hz)) + 8});
  RunMetrics metrics(s);
  Supervisor supervisor{c.min_override_pct, c.max_override_pct, c.max_override_step_pct,
                        static_cast<double>(s.machine.cnc.initial_override_pct)};
  supervisor.min_pct = std::min(c.min_override_pct, c.air_override_pct);
  supervisor.max_pct = std::max(c.max_override_pct, c.air_override_pct);

  const auto loop_ns = static_cast<std::int64_t>(std::llround(c.loop_period_s * 1e9));
  const auto loops_per_step = std::max<std::int64_t>(1, std::llround(c.controller_period_s / c.loop_period_s));
  const auto loops_per_trace = std::max<std::int64_t>(1, std::llround(c.trace_period_s / c.loop_period_s));
  const double step_dt_s = static_cast<double>(loops_per_step * loop_ns) * 1e-9;
  const auto max_loops = static_cast<std::int64_t>(std::ceil(s.time_limit_s / c.loop_period_s));
  const double path_length = s.machine.cnc.path_end_mm - s.machine.cnc.path_start_mm;

  std::array<DecodedForce, 256> block{};
  RunSummary summary;
  summary.scenario = s.name;
  summary.controller = std::string(controller_.name());
  summary.seed = s.seed;

  bool cutting = false;
  int command_pct = s.machine.cnc.initial_override_pct;
  core::FeedControlOutput out;
  std::uint32_t period_flags = 0;
  std::uint32_t step_flags = 0;
  DecodedForce last{};
  double last_progress = -1.0;

  std::int64_t loop = 0;
  for (; loop < max_loops && machine.cnc().cycle_running(); ++loop) {
    machine.advance(loop_ns);
    std::uint32_t ad_flags = 0;
    const std::size_t n = decode_ad_block(machine.ad_words(), dec, block, ad_flags);
    for (std::size_t i = 0; i < n; ++i) {
      conditioner.add(block[i].fx_n, block[i].fy_n, scan_dt_s);
      summary.peak_raw_resultant_n = std::max(summary.peak_raw_resultant_n, std::hypot(block[i].fx_n, block[i].fy_n));
    }
    if (n > 0) last = block[n - 1];
    if (ad_flags != 0) ++summary.fault_periods;
    period_flags |= ad_flags | (machine.truth().over_range ? kRunFlagOverRange : 0u);

    if ((loop + 1) % loops_per_step == 0) {
      const double force = conditioner.force_n();
      const double applied = machine.cnc().applied_override_pct();
      // Cut detection with hysteresis: in at the threshold, out at half of it.
      const bool was_cutting = cutting;
      cutting = cutting ? force > 0.5 * c.cut_detect_force_n : force > c.cut_detect_force_n;
      double request = c.air_override_pct;
      if (cutting) {
        if (!was_cutting) controller_.reset(applied);
        core::FeedControlInput in;
        in.force_n = force;
        in.reference_n = c.reference_force_n;
        in.applied_override_pct = applied;
        in.dt_s = step_dt_s;
        in.learning_allowed = true;
        out = controller_.step(in);
        request = out.override_pct;
      } else {
        out = core::FeedControlOutput{};
        out.override_pct = request;
      }
      command_pct = supervisor.apply(request);
      machine.cnc().write_g012(FanucCnc::g012_from_percent(command_pct));
      step_flags = supervisor.flags | (out.flags != 0 ? kRunFlagControllerFlags : 0u);
      metrics.add(machine.truth().t_s, machine.truth().x_mm, force, cutting, out.phase);
    }

    if (trace && (loop + 1) % loops_per_trace == 0) {
      const MachineTruth& t = machine.truth();
      TraceRow row;
      row.t_s = static_cast<double>(machine.t_ns()) * 1e-9;
      row.x_mm = t.x_mm;
      row.axial_depth_mm = t.depth.axial_mm;
      row.radial_depth_mm = t.depth.radial_mm;
      row.fx_n = last.fx_n;
      row.fy_n = last.fy_n;
      row.fz_n = last.fz_n;
      row.controlled_force_n = conditioner.force_n();
      row.reference_n = c.reference_force_n;
      row.override_command_pct = command_pct;
      row.override_applied_pct = machine.cnc().applied_override_pct();
      row.feed_mm_per_min = machine.cnc().actual_feed_mm_per_min();
      row.phase = out.phase;
      row.cost = out.cost;
      row.fault_flags = period_flags | step_flags;
      row.cutting = cutting;
      trace(row);
      period_flags = 0;
    }
    if (progress) {
      const double f = (machine.cnc().position_mm() - s.machine.cnc.path_start_mm) / path_length;
      if (f - last_progress >= 0.01) {
        progress(f);
        last_progress = f;
      }
    }
  }

  summary.completed = !machine.cnc().cycle_running();
  summary.machining_time_s = machine.cnc().machining_time_s();
  summary.simulated_time_s = static_cast<double>(machine.t_ns()) * 1e-9;
  metrics.finish(summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (progress) progress(1.0);
  return summary;
}

}  // namespace cncfnn::sim
