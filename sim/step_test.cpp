#include "sim/step_test.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "core/feed_controller.hpp"
#include "sim/closed_loop_runner.hpp"

namespace cncfnn::sim {
namespace {

// An open-loop "controller" that holds, steps and records (only the runner calls it).
class StepController final : public core::FeedController {
 public:
  StepController(double settle_s, double record_s, double step_pct)
      : settle_s_(settle_s), record_s_(record_s), step_pct_(step_pct) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "step_test"; }
  void reset(double override_pct) noexcept override {
    ++entries_;
    if (entries_ == 1) u0_ = override_pct;
  }
  [[nodiscard]] core::FeedControlOutput step(const core::FeedControlInput& in) noexcept override {
    core::FeedControlOutput out;
    out.phase = core::LearningPhase::kFrozen;
    if (entries_ == 1 && !done()) {
      t_s_ += in.dt_s;
      if (t_s_ <= settle_s_) {
        if (t_s_ > 0.5 * settle_s_) {
          pre_t_.push_back(t_s_ - settle_s_);
          pre_y_.push_back(in.force_n);
        }
      } else {
        record_.t_s.push_back(t_s_ - settle_s_);
        record_.force_n.push_back(in.force_n);
      }
    }
    out.override_pct = u0_ + (t_s_ > settle_s_ ? step_pct_ : 0.0);
    return out;
  }

  [[nodiscard]] bool done() const { return !record_.t_s.empty() && record_.t_s.back() >= record_s_ - 1e-9; }
  [[nodiscard]] int entries() const { return entries_; }
  /// The record with the pre-step trend (least-squares line over the last
  /// half of the settle time) taken out: a depth ramp under the step would
  /// otherwise look like part of the response.
  StepTestRecord take() {
    StepTestRecord r = record_;
    r.initial_override_pct = u0_;
    r.step_override_pct = step_pct_;
    const auto n = static_cast<double>(pre_t_.size());
    double st = 0, sy = 0, stt = 0, sty = 0;
    for (std::size_t i = 0; i < pre_t_.size(); ++i) {
      st += pre_t_[i];
      sy += pre_y_[i];
      stt += pre_t_[i] * pre_t_[i];
      sty += pre_t_[i] * pre_y_[i];
    }
    const double den = n * stt - st * st;
    const double slope = n > 1 && den > 0 ? (n * sty - st * sy) / den : 0.0;
    r.initial_force_n = n > 0 ? (sy - slope * st) / n : 0.0;  // the line at the step
    r.trend_n_per_s = slope;
    for (std::size_t i = 0; i < r.t_s.size(); ++i) r.force_n[i] -= slope * r.t_s[i];
    return r;
  }

 private:
  double settle_s_, record_s_, step_pct_;
  double u0_ = 100.0;
  double t_s_ = 0.0;
  std::vector<double> pre_t_, pre_y_;
  int entries_ = 0;
  StepTestRecord record_;
};

}  // namespace

StepTestRecord run_step_test(const Scenario& scenario) {
  const PiGpmSettings& g = scenario.pi_gpm;
  Scenario s = scenario;
  // Stop soon after the record: air distance at the idle override, settle, record, 5 s spare.
  const double v_air_mm_per_s =
      s.machine.cnc.programmed_feed_mm_per_min * std::max(s.control.air_override_pct, 1.0) / 100.0 / 60.0;
  const double air_mm = s.machine.geometry.segments().front().start_mm - s.machine.cnc.path_start_mm;
  s.time_limit_s = std::min(s.time_limit_s, std::max(air_mm, 0.0) / v_air_mm_per_s + g.step_settle_s +
                                                 g.step_record_s + 5.0);
  const double u_top = s.control.air_override_pct + g.step_override_pct;
  if (u_top > s.control.max_override_pct) {
    throw std::runtime_error("step test: override " + std::to_string(u_top) + " % after the step exceeds " +
                             "control.max_override_pct");
  }
  StepController ctl(g.step_settle_s, g.step_record_s, g.step_override_pct);
  ClosedLoopRunner runner(s, ctl);
  double step_time_s = -1.0, step_x_mm = 0.0;
  runner.run([&](const TraceRow& row) {
    // The step shows as the first command above the held override (1 % quantised).
    if (step_time_s < 0.0 && row.cutting && ctl.entries() == 1 &&
        row.override_command_pct >= s.control.air_override_pct + 0.5 * g.step_override_pct) {
      step_time_s = row.t_s;
      step_x_mm = row.x_mm;
    }
  });
  if (!ctl.done() || ctl.entries() != 1) {
    throw std::runtime_error("step test on scenario '" + scenario.name +
                             "': the cut ended or the time limit came before " + std::to_string(g.step_record_s) +
                             " s of response were recorded after " + std::to_string(g.step_settle_s) +
                             " s of settling (lengthen the first cut segment or shorten pi_gpm.step_*_s)");
  }
  StepTestRecord r = ctl.take();
  r.step_time_s = step_time_s;
  r.step_x_mm = step_x_mm;
  return r;
}

GpmPiTuning tune_gpm_pi(const Scenario& scenario) {
  GpmPiTuning t;
  t.record = run_step_test(scenario);
  const StepTestRecord& r = t.record;
  try {
    t.fit = core::identify_fopdt(r.t_s, r.force_n, r.step_override_pct, r.initial_force_n);
    core::PiFeedControllerConfig base = scenario.pi;
    base.min_override_pct = scenario.control.min_override_pct;
    base.max_override_pct = scenario.control.max_override_pct;
    t.tuning = core::tune_pi_from_margins(t.fit.model, scenario.pi_gpm.spec, scenario.control.controller_period_s, base);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("pi_gpm on scenario '" + scenario.name + "': " + e.what());
  }
  return t;
}

std::string describe(const GpmPiTuning& t, const PiGpmSettings& settings) {
  const core::FopdtModel& m = t.fit.model;
  const core::PiMarginTuning& u = t.tuning;
  std::ostringstream s;
  s.precision(4);
  s << "pi_gpm: step " << t.record.initial_override_pct << " -> "
    << t.record.initial_override_pct + t.record.step_override_pct << " % at x = " << t.record.step_x_mm
    << " mm (force " << t.record.initial_force_n << " N before, trend " << t.record.trend_n_per_s
    << " N/s removed)\n"
    << "  FOPDT: K = " << m.gain << " N/%, T = " << m.time_constant_s << " s, L = " << m.dead_time_s
    << " s (fit rms " << t.fit.rms_error << " N); design L + period/2 = " << u.design_plant.dead_time_s << " s\n"
    << "  spec Am = " << settings.spec.gain_margin << ", phi_m = " << settings.spec.phase_margin_deg << " deg -> Kc = "
    << u.gains.kc << " %/N, Ti = " << u.gains.ti_s << " s (kp = " << u.config.kp_pct_per_n
    << " %/N, ki = " << u.config.ki_pct_per_n_s << " %/(N s))\n"
    << "  achieved on the design model: Am = " << u.margins.gain_margin << ", phi_m = "
    << u.margins.phase_margin_rad * 180.0 / std::numbers::pi << " deg, w_g = " << u.margins.gain_crossover_rad_s
    << " rad/s, w_p = " << u.margins.phase_crossover_rad_s << " rad/s, "
    << (u.margins.stable() ? "closed loop stable" : "closed loop UNSTABLE") << "\n";
  return s.str();
}

}  // namespace cncfnn::sim
