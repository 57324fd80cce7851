#include "sim/coupled_scenario.hpp"

#include <fstream>
#include <sstream>

#include "config/config_error.hpp"
#include "config/yaml_reader.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::sim {

namespace {

using config::ConfigNode;
using config::Range;

constexpr double kMs = 1e-3;

double ms(ConfigNode& n, std::string_view key, double lo_ms, double hi_ms) {
  return n.get<double>(key, Range::closed(lo_ms, hi_ms)) * kMs;
}

void read_spindle(ConfigNode n, MachineConfig& m) {
  m.cnc.spindle.drive_time_constant_s = ms(n, "drive_time_constant_ms", 1.0, 5000.0);
  m.cnc.spindle.accel_limit_rpm_per_s = n.get<double>("accel_limit_rpm_per_s", Range::closed(1.0, 1e6));
  m.cnc.spindle.initial_override_pct = n.get<int>("initial_override_pct", 0, 254);
  m.load_meter.time_constant_s = ms(n, "load_meter_time_constant_ms", 1.0, 5000.0);
  m.load_meter.noise_w_rms = n.get<double>("load_meter_noise_w_rms", Range::closed(0.0, 1e5));
}

void read_loop(ConfigNode n, CoupledLoopSettings& c) {
  c.loop_period_s = ms(n, "loop_period_ms", 0.1, 10.0);
  c.controller_period_s = ms(n, "controller_period_ms", 0.1, 100.0);
  c.reference_force_n = n.get<double>("reference_force_n", Range::closed(1.0, 20000.0));
  c.reference_power_w = n.get<double>("reference_power_w", Range::closed(1.0, 1e6));
  c.reference_steps.clear();
  for (ConfigNode& step : n.children("reference_steps", 0, 100)) {
    ReferenceStep r;
    r.t_s = step.get<double>("t_s", Range::closed(0.0, 1e5));
    r.force_n = step.get<double>("force_n", Range::closed(1.0, 20000.0));
    r.power_w = step.get<double>("power_w", Range::closed(1.0, 1e6));
    if (!c.reference_steps.empty() && r.t_s <= c.reference_steps.back().t_s) {
      step.fail("t_s", "must be after the step before (" + config::format_number(c.reference_steps.back().t_s) + ")");
    }
    c.reference_steps.push_back(r);
  }
  c.reference_time_constant_s = ms(n, "reference_time_constant_ms", 1.0, 10000.0);
  c.feed_min_pct = n.get<double>("feed_min_pct", Range::closed(0.0, 254.0));
  c.feed_max_pct = n.get<double>("feed_max_pct", Range::closed(0.0, 254.0));
  c.spindle_min_pct = n.get<double>("spindle_min_pct", Range::closed(1.0, 254.0));
  c.spindle_max_pct = n.get<double>("spindle_max_pct", Range::closed(1.0, 254.0));
  c.max_step_pct = n.get<double>("max_step_pct", Range::closed(1.0, 254.0));
  c.cut_detect_force_n = n.get<double>("cut_detect_force_n", Range::closed(1.0, 20000.0));
  c.settle_time_s = n.get<double>("settle_time_s", Range::closed(0.0, 1000.0));
  c.event_window_s = n.get<double>("event_window_s", Range::open_closed(0.0, 1000.0));
  c.settle_band_pct = n.get<double>("settle_band_pct", Range::open_closed(0.0, 100.0));
  c.trace_period_s = ms(n, "trace_period_ms", 0.1, 1000.0);
  if (c.feed_max_pct < c.feed_min_pct) n.fail("feed_max_pct", "must be >= feed_min_pct");
  if (c.spindle_max_pct < c.spindle_min_pct) n.fail("spindle_max_pct", "must be >= spindle_min_pct");
  if (c.controller_period_s < c.loop_period_s) n.fail("controller_period_ms", "must be >= loop_period_ms");
}

void read_pi(ConfigNode n, PiPairSettings& p) {
  p.force_kp_pct_per_n = n.get<double>("force_kp_pct_per_n", Range::closed(0.0, 100.0));
  p.force_ki_pct_per_n_s = n.get<double>("force_ki_pct_per_n_s", Range::closed(0.0, 1000.0));
  p.power_kp_pct_per_kw = n.get<double>("power_kp_pct_per_kw", Range::closed(0.0, 1e4));
  p.power_ki_pct_per_kw_s = n.get<double>("power_ki_pct_per_kw_s", Range::closed(0.0, 1e5));
}

void read_robust(ConfigNode n, RobustCoupledSettings& r) {
  r.alpha_per_s = n.get<double>("alpha_per_s", Range::open_closed(0.0, 1000.0));
  r.rho = n.get<double>("rho", Range::open_closed(0.0, 1e6));
  r.q = n.get<double>("q", Range::open_closed(0.0, 1e6));
  r.term_centres = n.get_doubles("term_centres", 0.0, 10.0, 1, 9);
  r.curvature = n.get<double>("curvature", Range::open_closed(0.0, 100.0));
  r.theta_rate = n.get<double>("theta_rate", Range::closed(0.0, 1e6));
  r.omega_rate = n.get<double>("omega_rate", Range::closed(0.0, 1e6));
  r.omega_coupling_rate = n.get<double>("omega_coupling_rate", Range::closed(0.0, 1e6));
  r.vartheta_rate = n.get<double>("vartheta_rate", Range::closed(0.0, 1e6));
  r.sigma_theta = n.get<double>("sigma_theta", Range::closed(0.0, 1e3));
  r.sigma_vartheta = n.get<double>("sigma_vartheta", Range::closed(0.0, 1e3));
  r.tanh_width = n.get<double>("tanh_width", Range::open_closed(0.0, 1e3));
  r.dead_zone = n.get<double>("dead_zone", Range::closed(0.0, 1e3));
  r.theta_max = n.get<double>("theta_max", Range::open_closed(0.0, 1e6));
  r.omega_max = n.get<double>("omega_max", Range::open_closed(0.0, 1e6));
  r.vartheta_max = n.get<double>("vartheta_max", Range::open_closed(0.0, 1e6));
  r.boundary_layer = n.get<double>("boundary_layer", Range::open_closed(0.0, 1e6));
  r.rate_limit_per_s = n.get<double>("rate_limit_per_s", Range::open_closed(0.0, 100.0));
  r.windup_tolerance_pct = n.get<double>("windup_tolerance_pct", Range::open_closed(0.5, 100.0));
  r.adapt_delay_s = n.get<double>("adapt_delay_s", Range::closed(0.0, 1000.0));
}

}  // namespace

CoupledScenario parse_coupled_scenario(const std::string& text, const std::string& name,
                                       const std::string& materials_path) {
  config::YamlReader reader = config::YamlReader::from_string(text, name);
  ConfigNode root = reader.root();
  CoupledScenario s;
  s.name = root.get<std::string>("name");
  s.description = root.get<std::string>("description");
  s.seed = static_cast<std::uint64_t>(root.get<std::int64_t>("seed", 0, 1'000'000'000));
  s.time_limit_s = root.get<double>("time_limit_s", Range::open_closed(0.0, 3600.0));
  s.machine = read_machine_config(root, materials_path);
  read_spindle(root.child("spindle"), s.machine);
  read_loop(root.child("coupled"), s.loop);
  read_pi(root.child("pi_diagonal"), s.pi_diagonal);
  read_pi(root.child("pi_crossed"), s.pi_crossed);
  read_robust(root.child("robust"), s.robust);
  s.machine.max_advance_s = 2.0 * s.loop.loop_period_s;
  if (s.loop.loop_period_s * s.machine.adc.scan_rate_hz > 64.0) {
    root.child("coupled").fail("loop_period_ms", "must hold at most 64 A/D scans per loop");
  }
  if (s.machine.geometry.segments().empty()) root.child("workpiece").fail("segments", "needs at least one segment");
  reader.finish();
  return s;
}

CoupledScenario load_coupled_scenario(const std::string& path, const std::string& materials_path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::ConfigError({config::ConfigProblem{path, 0, 0, "cannot open file for reading"}});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_coupled_scenario(text.str(), path, materials_path);
}

}  // namespace cncfnn::sim
