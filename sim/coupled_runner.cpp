#include "sim/coupled_runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/force_conditioner.hpp"
#include "sim/ad_decoder.hpp"
#include "sim/machine_model.hpp"

namespace cncfnn::sim {

namespace {

// Clamp, slew limit and 1 % quantisation of one override (the supervisor's share).
struct OverrideSupervisor {
  double min_pct;
  double max_pct;
  double max_step_pct;
  double last_pct;

  int apply(double request_pct) {
    double u = std::isfinite(request_pct) ? request_pct : last_pct;
    u = std::clamp(u, min_pct, max_pct);
    u = std::clamp(u, last_pct - max_step_pct, last_pct + max_step_pct);
    last_pct = u;
    return static_cast<int>(std::lround(u));
  }
};

// First-order prefilter of a reference, exact discretisation; also gives the rate.
struct Prefilter {
  double value;
  double target;
  double time_constant_s;
  void step(double dt_s) { value += (1.0 - std::exp(-dt_s / time_constant_s)) * (target - value); }
  [[nodiscard]] double rate() const { return (target - value) / time_constant_s; }
};

// Depth changes along the path: x where the axial depth of adjacent segments differs.
std::vector<double> depth_change_positions(const CutGeometry& g) {
  std::vector<double> xs;
  const auto& s = g.segments();
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i].start_mm <= s[i - 1].end_mm + 1e-9 && s[i].axial_depth_start_mm != s[i - 1].axial_depth_end_mm) {
      xs.push_back(s[i].start_mm);
    }
  }
  return xs;
}

struct OpenEvent {
  std::size_t index;
  double t_end_s;
};

}  // namespace

CoupledSummary run_coupled(const CoupledScenario& s, CoupledController& controller,
                           const std::function<void(const CoupledTraceRow&)>& trace) {
  const CoupledLoopSettings& c = s.loop;
  MachineModel machine(s.machine, s.seed);
  const double scan_dt_s = static_cast<double>(machine.scan_period_ns()) * 1e-9;

  const AdDecoderConfig dec = machine.decoder_config();
  // The tooth-peak window spans a tooth period at the slowest allowed spindle
  // speed (the conditioner's window is fixed): at faster speeds it holds a
  // little more than one period, whose peak is the same in a steady cut.
  const double tooth_period_s =
      core::ForceConditioner::tooth_period_s(s.machine.spindle_rpm * c.spindle_min_pct / 100.0, s.machine.tool.teeth);
  core::ForceConditioner conditioner({core::ConditioningMode::kToothPeak, tooth_period_s, 10.0,
                                      static_cast<int>(std::ceil(tooth_period_s * s.machine.adc.scan_rate_hz)) + 8});

  const int initial_feed = s.machine.cnc.initial_override_pct;
  const int initial_spindle = s.machine.cnc.spindle.initial_override_pct;
  OverrideSupervisor feed_sup{c.feed_min_pct, c.feed_max_pct, c.max_step_pct, static_cast<double>(initial_feed)};
  OverrideSupervisor spindle_sup{c.spindle_min_pct, c.spindle_max_pct, c.max_step_pct,
                                 static_cast<double>(initial_spindle)};
  Prefilter force_ref{c.reference_force_n, c.reference_force_n, c.reference_time_constant_s};
  Prefilter power_ref{c.reference_power_w, c.reference_power_w, c.reference_time_constant_s};
  std::size_t next_ref_step = 0;

  const auto loop_ns = static_cast<std::int64_t>(std::llround(c.loop_period_s * 1e9));
  const auto loops_per_step = std::max<std::int64_t>(1, std::llround(c.controller_period_s / c.loop_period_s));
  const auto loops_per_trace = std::max<std::int64_t>(1, std::llround(c.trace_period_s / c.loop_period_s));
  const double step_dt_s = static_cast<double>(loops_per_step * loop_ns) * 1e-9;
  const auto max_loops = static_cast<std::int64_t>(std::ceil(s.time_limit_s / c.loop_period_s));

  CoupledSummary sum;
  sum.controller = std::string(controller.name());
  // One event per reference step (named by the reference that changed; force
  // wins if both do), then one per depth change.
  sum.events.resize(c.reference_steps.size());
  for (std::size_t i = 0; i < c.reference_steps.size(); ++i) {
    const double prev_f = i == 0 ? c.reference_force_n : c.reference_steps[i - 1].force_n;
    sum.events[i].kind = c.reference_steps[i].force_n != prev_f ? "force_ref" : "power_ref";
  }
  const std::vector<double> depth_x = depth_change_positions(s.machine.geometry);
  const std::size_t first_depth_event = sum.events.size();
  sum.events.resize(first_depth_event + depth_x.size(), CoupledEvent{"depth"});
  std::size_t next_depth = 0;
  const double tool_radius_mm = 0.5 * s.machine.tool.diameter_mm;
  std::vector<OpenEvent> open;

  std::array<DecodedForce, 256> block{};
  bool cutting = false;
  bool entered = false;
  int feed_cmd = initial_feed;
  int spindle_cmd = initial_spindle;
  double sum_e2_force = 0.0, sum_e2_power = 0.0, sum_feed = 0.0, sum_spindle = 0.0;
  double sum_q2_force = 0.0, sum_q2_power = 0.0;
  std::uint32_t flags = 0;

  for (std::int64_t loop = 0; loop < max_loops && machine.cnc().cycle_running(); ++loop) {
    machine.advance(loop_ns);
    std::uint32_t ad_flags = 0;
    const std::size_t n = decode_ad_block(machine.ad_words(), dec, block, ad_flags);
    for (std::size_t i = 0; i < n; ++i) conditioner.add(block[i].fx_n, block[i].fy_n, scan_dt_s);
    const double t = static_cast<double>(machine.t_ns()) * 1e-9;

    if ((loop + 1) % loops_per_step == 0) {
      while (next_ref_step < c.reference_steps.size() && t >= c.reference_steps[next_ref_step].t_s) {
        force_ref.target = c.reference_steps[next_ref_step].force_n;
        power_ref.target = c.reference_steps[next_ref_step].power_w;
        sum.events[next_ref_step].t_s = t;
        open.push_back({next_ref_step, t + c.event_window_s});
        ++next_ref_step;
      }
      // The cutter's leading edge reaches a depth change one radius before the axis.
      while (next_depth < depth_x.size() && machine.truth().x_mm + tool_radius_mm >= depth_x[next_depth]) {
        sum.events[first_depth_event + next_depth].t_s = t;
        open.push_back({first_depth_event + next_depth, t + c.event_window_s});
        ++next_depth;
      }
      force_ref.step(step_dt_s);
      power_ref.step(step_dt_s);
      const double force = conditioner.force_n();
      const double power = machine.measured_spindle_power_w();
      const bool was_cutting = cutting;
      cutting = cutting ? force > 0.5 * c.cut_detect_force_n : force > c.cut_detect_force_n;
      double feed_request = 100.0;
      double spindle_request = 100.0;
      flags = 0;
      if (cutting) {
        if (!was_cutting) {
          controller.reset(machine.cnc().applied_override_pct(), machine.cnc().applied_spindle_override_pct());
          if (!entered) sum.cut_entry_t_s = t;
          entered = true;
        }
        CoupledInput in;
        in.force_n = force;
        in.power_w = power;
        in.force_ref_n = force_ref.value;
        in.force_ref_rate_n_per_s = force_ref.rate();
        in.power_ref_w = power_ref.value;
        in.power_ref_rate_w_per_s = power_ref.rate();
        in.applied_feed_pct = machine.cnc().applied_override_pct();
        in.applied_spindle_pct = machine.cnc().applied_spindle_override_pct();
        in.dt_s = step_dt_s;
        const CoupledOutput out = controller.step(in);
        feed_request = out.feed_pct;
        spindle_request = out.spindle_pct;
        flags = out.flags;
        if (out.flags != 0) ++sum.controller_flag_steps;
      }
      if (!std::isfinite(feed_request) || !std::isfinite(spindle_request) || !std::isfinite(force) ||
          !std::isfinite(power)) {
        sum.bounded = false;
      }
      feed_cmd = feed_sup.apply(feed_request);
      spindle_cmd = spindle_sup.apply(spindle_request);
      machine.cnc().write_g012(FanucCnc::g012_from_percent(feed_cmd));
      machine.cnc().write_g030(FanucCnc::g030_from_percent(spindle_cmd));

      const double ef = (force - force_ref.value) / force_ref.value * 100.0;
      const double ep = (power - power_ref.value) / power_ref.value * 100.0;
      if (cutting) {
        sum.peak_force_n = std::max(sum.peak_force_n, force);
        sum.peak_true_power_w = std::max(sum.peak_true_power_w, machine.truth().spindle_power_w);
        for (const OpenEvent& e : open) {
          CoupledEvent& ev = sum.events[e.index];
          ev.force_overshoot_pct = std::max(ev.force_overshoot_pct, ef);
          ev.power_overshoot_pct = std::max(ev.power_overshoot_pct, ep);
          ev.force_peak_dev_pct = std::max(ev.force_peak_dev_pct, std::abs(ef));
          ev.power_peak_dev_pct = std::max(ev.power_peak_dev_pct, std::abs(ep));
          const double since_s = t - ev.t_s;
          if (std::abs(ef) > c.settle_band_pct) ev.force_recovery_s = since_s;
          if (std::abs(ep) > c.settle_band_pct) ev.power_recovery_s = since_s;
        }
      }
      std::erase_if(open, [t](const OpenEvent& e) { return t > e.t_end_s; });
      if (cutting && entered && t >= sum.cut_entry_t_s + c.settle_time_s) {
        ++sum.evaluated_samples;
        sum_e2_force += ef * ef;
        sum_e2_power += ep * ep;
        sum.force_peak_error_pct = std::max(sum.force_peak_error_pct, std::abs(ef));
        sum.power_peak_error_pct = std::max(sum.power_peak_error_pct, std::abs(ep));
        sum_feed += machine.cnc().applied_override_pct();
        sum_spindle += machine.cnc().applied_spindle_override_pct();
        if (open.empty()) {
          ++sum.quiet_samples;
          sum_q2_force += ef * ef;
          sum_q2_power += ep * ep;
        }
      }
    }

    if (trace && (loop + 1) % loops_per_trace == 0) {
      const MachineTruth& tr = machine.truth();
      CoupledTraceRow row;
      row.t_s = t;
      row.x_mm = tr.x_mm;
      row.axial_depth_mm = tr.depth.axial_mm;
      row.force_n = conditioner.force_n();
      row.force_ref_n = force_ref.value;
      row.power_w = machine.measured_spindle_power_w();
      row.true_power_w = tr.spindle_power_w;
      row.power_ref_w = power_ref.value;
      row.feed_cmd_pct = feed_cmd;
      row.spindle_cmd_pct = spindle_cmd;
      row.feed_applied_pct = machine.cnc().applied_override_pct();
      row.spindle_applied_pct = machine.cnc().applied_spindle_override_pct();
      row.feed_mm_per_min = machine.cnc().actual_feed_mm_per_min();
      row.spindle_rpm = machine.cnc().spindle_rpm();
      row.flags = flags;
      row.cutting = cutting;
      trace(row);
    }
  }
  sum.completed = !machine.cnc().cycle_running();
  sum.machining_time_s = machine.cnc().machining_time_s();
  if (sum.evaluated_samples > 0) {
    const auto k = static_cast<double>(sum.evaluated_samples);
    sum.force_rms_error_pct = std::sqrt(sum_e2_force / k);
    sum.power_rms_error_pct = std::sqrt(sum_e2_power / k);
    sum.mean_feed_pct = sum_feed / k;
    sum.mean_spindle_pct = sum_spindle / k;
  }
  if (sum.quiet_samples > 0) {
    const auto k = static_cast<double>(sum.quiet_samples);
    sum.force_rms_quiet_pct = std::sqrt(sum_q2_force / k);
    sum.power_rms_quiet_pct = std::sqrt(sum_q2_power / k);
  }
  return sum;
}

}  // namespace cncfnn::sim
