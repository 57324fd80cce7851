#include "sim/scenario_schema.hpp"

#include <array>

namespace cncfnn::sim::detail {

namespace {

using config::Range;

constexpr double kMs = 1e-3;

template <class E>
void choice(ScenarioVisitor& v, std::string_view key, E& value, std::initializer_list<std::string_view> names) {
  int index = static_cast<int>(value);
  v.choice(key, index, names);
  value = static_cast<E>(index);
}

void integer(ScenarioVisitor& v, std::string_view key, int& value, int min, int max) {
  std::int64_t x = value;
  v.integer(key, x, min, max);
  value = static_cast<int>(x);
}

// The FNN controller's inputs e, ec: one word for both or [kind_e, kind_ec].
void memberships(ScenarioVisitor& v, std::string_view key, core::InputMemberships& m) {
  std::array<int, 2> index{static_cast<int>(m[0]), static_cast<int>(m[1])};
  v.choices(key, index, {"gaussian", "fnn5"}, "one per input: e, ec");
  for (int i = 0; i < 2; ++i) m.set(i, static_cast<core::MembershipKind>(index[static_cast<std::size_t>(i)]));
}

void channel(ScenarioVisitor& v, std::string_view key, std::uint8_t& value) {
  std::int64_t x = value;
  v.integer(key, x, 0, 15);
  value = static_cast<std::uint8_t>(x);
}

}  // namespace

void visit_machine(ScenarioVisitor& v, MachineConfig& m) {
  v.begin("tool");
  choice(v, "type", m.tool.type, {"ball_end", "flat_end"});
  v.number("diameter_mm", m.tool.diameter_mm, Range::closed(0.5, 100.0), 1.0);
  integer(v, "teeth", m.tool.teeth, 1, 12);
  v.number("helix_deg", m.tool.helix_deg, Range::closed_open(0.0, 60.0), 1.0);
  integer(v, "axial_disks", m.axial_disks, 1, 500);
  v.end();

  v.begin("workpiece");
  v.material("material", m.material);
  v.segments("segments", m.geometry);
  v.end();

  v.begin("cutting");
  v.number("spindle_rpm", m.spindle_rpm, Range::closed(10.0, 60000.0), 1.0);
  choice(v, "milling_mode", m.milling_mode, {"up", "down"});
  v.number("programmed_feed_mm_per_min", m.cnc.programmed_feed_mm_per_min, Range::open_closed(0.0, 20000.0), 1.0);
  v.number("path_start_mm", m.cnc.path_start_mm, Range::closed(-10000.0, 10000.0), 1.0);
  v.number("path_end_mm", m.cnc.path_end_mm, Range::closed(-10000.0, 10000.0), 1.0);
  v.end();

  v.begin("dynamometer");
  v.number("sensitivity_x_pc_per_n", m.dynamometer.sensitivity_x_pc_per_n, Range::closed(-100.0, -0.1), 1.0);
  v.number("sensitivity_y_pc_per_n", m.dynamometer.sensitivity_y_pc_per_n, Range::closed(-100.0, -0.1), 1.0);
  v.number("sensitivity_z_pc_per_n", m.dynamometer.sensitivity_z_pc_per_n, Range::closed(-100.0, -0.1), 1.0);
  v.number("range_xy_n", m.dynamometer.range_xy_n, Range::open_closed(0.0, 100000.0), 1.0);
  v.number("range_z_min_n", m.dynamometer.range_z_min_n, Range::closed_open(-100000.0, 0.0), 1.0);
  v.number("range_z_max_n", m.dynamometer.range_z_max_n, Range::open_closed(0.0, 100000.0), 1.0);
  v.number("natural_frequency_hz", m.dynamometer.natural_frequency_hz, Range::closed(100.0, 20000.0), 1.0);
  v.number("damping_ratio", m.dynamometer.damping_ratio, Range::open(0.0, 1.0), 1.0);
  v.end();

  v.begin("amplifier");
  v.number("scale_xy_n_per_v", m.amplifier.scale_xy_n_per_v, Range::closed(0.1, 100000.0), 1.0);
  v.number("scale_z_n_per_v", m.amplifier.scale_z_n_per_v, Range::closed(0.1, 100000.0), 1.0);
  v.number("output_limit_v", m.amplifier.output_limit_v, Range::closed(1.0, 15.0), 1.0);
  v.number("lowpass_cutoff_hz", m.amplifier.lowpass_cutoff_hz, Range::closed(10.0, 5000.0), 1.0);
  v.number("noise_n_rms", m.amplifier.noise_n_rms, Range::closed(0.0, 1000.0), 1.0);
  v.number("drift_pc_per_s", m.amplifier.drift_pc_per_s, Range::closed(-1000.0, 1000.0), 1.0);
  v.end();

  v.begin("adc");
  int range_code = m.adc.range_code;
  v.choice("range", range_code,
           {"bipolar_5v", "bipolar_0.5v", "bipolar_0.05v", "bipolar_0.005v", "unipolar_10v", "unipolar_1v",
            "unipolar_0.1v", "unipolar_0.01v", "bipolar_10v", "bipolar_1v", "bipolar_0.1v", "bipolar_0.01v"});
  m.adc.range_code = range_code;
  v.number("scan_rate_hz", m.adc.scan_rate_hz, Range::closed(1000.0, 100000.0 / 3.0), 1.0);
  channel(v, "channel_x", m.adc.channel_x);
  channel(v, "channel_y", m.adc.channel_y);
  channel(v, "channel_z", m.adc.channel_z);
  v.end();

  v.begin("cnc");
  v.number("pmc_scan_ms", m.cnc.pmc_scan_s, Range::closed(1.0, 100.0), kMs);
  v.number("drive_dead_time_ms", m.cnc.drive_dead_time_s, Range::closed(0.0, 500.0), kMs);
  v.number("drive_time_constant_ms", m.cnc.drive_time_constant_s, Range::closed(1.0, 2000.0), kMs);
  v.number("drive_accel_limit_mm_per_s2", m.cnc.drive_accel_limit_mm_per_s2, Range::closed(1.0, 100000.0), 1.0);
  integer(v, "initial_override_pct", m.cnc.initial_override_pct, 0, 254);
  v.end();
}

namespace {

void visit_control(ScenarioVisitor& v, ControlSettings& c) {
  v.begin("control");
  choice(v, "controller", c.controller, {"fnn", "fuzzy", "pi", "constant", "pi_gpm"});
  v.number("reference_force_n", c.reference_force_n, Range::closed(1.0, 20000.0), 1.0);
  v.number("loop_period_ms", c.loop_period_s, Range::closed(0.1, 10.0), kMs);
  v.number("controller_period_ms", c.controller_period_s, Range::closed(0.1, 100.0), kMs);
  choice(v, "conditioning", c.conditioning, {"tooth_peak", "tooth_mean", "lowpass"});
  v.number("lowpass_cutoff_hz", c.lowpass_cutoff_hz, Range::closed(0.1, 1000.0), 1.0);
  v.number("min_override_pct", c.min_override_pct, Range::closed(0.0, 254.0), 1.0);
  v.number("max_override_pct", c.max_override_pct, Range::closed(0.0, 254.0), 1.0);
  v.number("slew_up_pct_per_s", c.slew_up_pct_per_s, Range::open_closed(0.0, 1e5), 1.0);
  v.number("slew_down_pct_per_s", c.slew_down_pct_per_s, Range::open_closed(0.0, 1e5), 1.0);
  v.number("air_override_pct", c.air_override_pct, Range::closed(0.0, 254.0), 1.0);
  v.number("entry_override_pct", c.entry_override_pct, Range::closed(0.0, 254.0), 1.0);
  v.number("entry_time_ms", c.entry_time_s, Range::closed(0.0, 10000.0), kMs);
  v.number("cut_detect_force_n", c.cut_detect_force_n, Range::closed(1.0, 20000.0), 1.0);
  v.number("overload_force_n", c.overload_force_n, Range::closed(1.0, 1e5), 1.0);
  v.number("settle_band_pct", c.settle_band_pct, Range::closed(0.1, 50.0), 1.0);
  v.number("trace_period_ms", c.trace_period_s, Range::closed(0.1, 1000.0), kMs);
  v.end();
}

void visit_fnn(ScenarioVisitor& v, core::FnnFeedControllerConfig& f) {
  v.begin("fnn");
  choice(v, "tnorm", f.tnorm, {"min", "product"});
  memberships(v, "membership", f.membership);  // fnn5: 9 components (kFnn5Components)
  v.number("error_range_n", f.error_range_n, Range::open_closed(0.0, 1e6), 1.0);
  v.number("error_rate_range_n_per_s", f.error_rate_range_n_per_s, Range::open_closed(0.0, 1e9), 1.0);
  v.number("output_gain_pct", f.output_gain_pct, Range::open_closed(0.0, 100.0), 1.0);
  v.number("feedback_error_gain_pct_per_n", f.feedback_error_gain_pct_per_n, Range::open_closed(0.0, 100.0), 1.0);
  v.number("reference_time_constant_ms", f.reference_time_constant_s, Range::closed(0.0, 10000.0), kMs);
  integer(v, "learning_delay_steps", f.learning_delay_steps, 0, core::kMaxLearningDelay);
  v.number("override_max_pct", f.override_max_pct, Range::open_closed(0.0, 254.0), 1.0);
  core::CombinedLearningConfig& l = f.learning_config;
  v.begin("learning");
  choice(v, "cost", l.cost, {"quadratic", "quartic"});
  choice(v, "rate_mode", l.rate_mode, {"fixed", "optimal"});
  v.number("eta_wa", l.eta_wa, Range::closed(0.0, 10.0), 1.0);
  v.number("eta_centre", l.eta_centre, Range::closed(0.0, 10.0), 1.0);
  v.number("eta_sigma", l.eta_sigma, Range::closed(0.0, 10.0), 1.0);
  v.number("eta_wf", l.eta_wf, Range::closed(0.0, 10.0), 1.0);
  v.number("eta_w23", l.eta_w23, Range::closed(0.0, 10.0), 1.0);
  v.number("weight_wa", l.weight_wa, Range::closed(0.0, 100.0), 1.0);
  v.number("weight_centre", l.weight_centre, Range::closed(0.0, 100.0), 1.0);
  v.number("weight_sigma", l.weight_sigma, Range::closed(0.0, 100.0), 1.0);
  v.number("weight_wf", l.weight_wf, Range::closed(0.0, 100.0), 1.0);
  v.number("weight_w23", l.weight_w23, Range::closed(0.0, 100.0), 1.0);
  v.number("step_fraction", l.step_fraction, Range::open_closed(0.0, 2.0), 1.0);
  v.number("max_step_fraction", l.max_step_fraction, Range::open(0.0, 2.0), 1.0);
  v.number("eps_ebp", l.eps_ebp, Range::open_closed(0.0, 1e6), 1.0);
  v.number("eps_sn", l.eps_sn, Range::open_closed(0.0, 1e6), 1.0);
  v.number("back_to_ebp_factor", l.back_to_ebp_factor, Range::closed(1.0, 1e6), 1.0);
  v.number("resume_sn_factor", l.resume_sn_factor, Range::closed(1.0, 1e6), 1.0);
  v.number("cost_filter", l.cost_filter, Range::open_closed(0.0, 1.0), 1.0);
  v.number("forgetting", l.forgetting, Range::open_closed(0.0, 1.0), 1.0);
  v.number("initial_covariance", l.initial_covariance, Range::open_closed(0.0, 1e9), 1.0);
  v.number("max_covariance_trace", l.max_covariance_trace, Range::open_closed(0.0, 1e12), 1.0);
  v.number("min_sigma", l.min_sigma, Range::open_closed(0.0, 6.0), 1.0);
  v.number("min_centre_gap", l.min_centre_gap, Range::closed(0.0, 6.0), 1.0);
  v.number("gain_ratio_min", l.gain_ratio_min, Range::open_closed(0.0, 1.0), 1.0);
  v.number("gain_ratio_max", l.gain_ratio_max, Range::closed(1.0, 1e6), 1.0);
  v.number("consequent_limit", l.consequent_limit, Range::open_closed(0.0, 100.0), 1.0);
  v.end();
  v.end();
}

}  // namespace

void visit_scenario(ScenarioVisitor& v, Scenario& s) {
  v.text("name", s.name);
  v.text("description", s.description);
  std::int64_t seed = static_cast<std::int64_t>(s.seed);
  v.integer("seed", seed, 0, std::int64_t{1} << 53);  // exact as a double
  s.seed = static_cast<std::uint64_t>(seed);
  v.number("time_limit_s", s.time_limit_s, Range::open_closed(0.0, 36000.0), 1.0);
  visit_machine(v, s.machine);
  visit_control(v, s.control);
  v.begin("pi");
  v.number("kp_pct_per_n", s.pi.kp_pct_per_n, Range::closed(0.0, 100.0), 1.0);
  v.number("ki_pct_per_n_s", s.pi.ki_pct_per_n_s, Range::closed(0.0, 1000.0), 1.0);
  v.number("windup_tolerance_pct", s.pi.windup_tolerance_pct, Range::open_closed(0.0, 100.0), 1.0);
  v.end();
  v.begin("pi_gpm");
  v.number("gain_margin", s.pi_gpm.spec.gain_margin, Range::open_closed(1.0, 20.0), 1.0);
  v.number("phase_margin_deg", s.pi_gpm.spec.phase_margin_deg, Range::open(0.0, 90.0), 1.0);
  v.number("step_override_pct", s.pi_gpm.step_override_pct, Range::closed(1.0, 150.0), 1.0);
  v.number("step_settle_s", s.pi_gpm.step_settle_s, Range::open_closed(0.0, 600.0), 1.0);
  v.number("step_record_s", s.pi_gpm.step_record_s, Range::open_closed(0.0, 600.0), 1.0);
  v.end();
  v.begin("constant");
  v.number("override_pct", s.constant.override_pct, Range::closed(0.0, 254.0), 1.0);
  v.end();
  visit_fnn(v, s.fnn);
}

}  // namespace cncfnn::sim::detail
