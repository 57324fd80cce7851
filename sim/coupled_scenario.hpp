#pragma once
// Scenario of the coupled experiment (issue 7, "In the CNC"): regulate the
// cutting force and the spindle power through the feed and spindle-speed
// overrides. The machine sections are those of an ordinary scenario file
// (read_machine_config); `spindle`, `coupled`, `pi_diagonal`, `pi_crossed`
// and `robust` are this experiment's own. Every key required, units in the
// names, every problem reported with its key path (the strict reader).

#include <cstdint>
#include <string>
#include <vector>

#include "sim/machine_model.hpp"

namespace cncfnn::sim {

/// From t_s on, the references are force_n and power_w (reached through the prefilter).
struct ReferenceStep {
  double t_s = 0.0;
  double force_n = 0.0;
  double power_w = 0.0;
};

struct CoupledLoopSettings {
  double loop_period_s = 0.001;             ///< A/D block read and conditioning
  double controller_period_s = 0.008;       ///< one PMC scan
  double reference_force_n = 1700.0;        ///< tooth-peak resultant, cutting plane
  double reference_power_w = 2400.0;        ///< spindle cutting power (load meter)
  std::vector<ReferenceStep> reference_steps;
  double reference_time_constant_s = 0.3;   ///< first-order prefilter, the same for every controller
  double feed_min_pct = 10.0;
  double feed_max_pct = 200.0;
  double spindle_min_pct = 50.0;
  double spindle_max_pct = 160.0;
  double max_step_pct = 10.0;               ///< slew limit per controller period, each override
  double cut_detect_force_n = 200.0;
  double settle_time_s = 2.0;               ///< after cut entry, left out of the RMS and peak errors
  double event_window_s = 3.0;              ///< after a reference step or depth change
  double settle_band_pct = 5.0;             ///< recovery: back within this band of the reference
  double trace_period_s = 0.008;
};

/// Gains of two independent PI loops (core::PiFeedController each).
struct PiPairSettings {
  double force_kp_pct_per_n = 0.0;
  double force_ki_pct_per_n_s = 0.0;
  double power_kp_pct_per_kw = 0.0;
  double power_ki_pct_per_kw_s = 0.0;
};

/// The m = 2 robust neuro-fuzzy controller on normalised outputs
/// y = (F / F_ref, P / P_ref) with the override rates (1/s) as its input.
struct RobustCoupledSettings {
  double alpha_per_s = 2.0;                 ///< error dynamics e' = -alpha e, both outputs
  double rho = 1.0;                         ///< Riccati-like eq. (25), gradient law
  double q = 1.0;                           ///< Q = Q' (1 x 1)
  std::vector<double> term_centres = {0.7, 1.0, 1.3};  ///< per normalised output; 3 x 3 rules
  double curvature = 0.05;                  ///< a of exp(-(y - m)^2 / a)
  double theta_rate = 1.0;
  double omega_rate = 1.0;                  ///< diagonal blocks omega_ii
  double omega_coupling_rate = 1.0;         ///< off-diagonal blocks omega_ij
  double vartheta_rate = 40.0;
  double sigma_theta = 0.002;
  double sigma_vartheta = 0.002;
  double tanh_width = 0.005;
  double dead_zone = 0.0;
  double theta_max = 10.0;
  double omega_max = 10.0;
  double vartheta_max = 10.0;
  double boundary_layer = 0.5;
  double rate_limit_per_s = 1.5;            ///< |override rate| <= this (fraction per second)
  double windup_tolerance_pct = 1.5;        ///< re-base the integrated override on the applied one beyond this
  /// No adaptation for this long after cut entry: while the cutter enters the
  /// material, force and power rise with the engagement, not with the
  /// overrides, and adapting G^ on that drives it singular (seen: G^_22 < 0).
  double adapt_delay_s = 1.0;
};

struct CoupledScenario {
  std::string name = "coupled";
  std::string description;
  std::uint64_t seed = 1;
  double time_limit_s = 60.0;
  MachineConfig machine;
  CoupledLoopSettings loop;
  PiPairSettings pi_diagonal;  ///< feed -> force, spindle -> power
  PiPairSettings pi_crossed;   ///< feed -> power, spindle -> force
  RobustCoupledSettings robust;
};

/// Loads a coupled scenario; throws config::ConfigError with every problem.
[[nodiscard]] CoupledScenario load_coupled_scenario(const std::string& path,
                                                    const std::string& materials_path = default_materials_path());
[[nodiscard]] CoupledScenario parse_coupled_scenario(const std::string& text, const std::string& name,
                                                     const std::string& materials_path = default_materials_path());

}  // namespace cncfnn::sim
