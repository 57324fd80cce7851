#pragma once
// PI gains of the feed controller from gain and phase margin specifications
// (Lee-Teng Section 4 with the exact solver of core/gain_phase_margin.hpp):
// an identified first-order-plus-dead-time model of override -> conditioned
// force, K e^{-Ls} / (1 + Ts), plus (Am, phi_m) give Gc = Kc (1 + 1/(Ti s)),
// i.e. kp = Kc (% per N) and ki = Kc / Ti (% per N s) of PiFeedController.
// Start-up code (allocates, throws); nothing here runs in the loop.

#include <string>
#include <vector>

#include "core/fopdt_identification.hpp"
#include "core/gain_phase_margin.hpp"
#include "core/pi_feed_controller.hpp"

namespace cncfnn::core {

struct PiMarginSpec {
  /// Am: the loop tolerates a plant gain up to Am x the identified one. 3
  /// covers the cut-depth range of the reference scenarios (force ~ depth:
  /// 2 -> 3.5 mm is 1.75x) with room for the model error of a FOPDT fit.
  double gain_margin = 3.0;
  /// phi_m = 60 deg: a well-damped force response (little overshoot, which
  /// is what loads the tool), the textbook choice with Am = 3 (Ho et al.).
  double phase_margin_deg = 60.0;

  /// Every problem as "field = value: must be ..."; empty when valid.
  /// Am in (1, 20], phi_m in (0, 90) deg (a PI on a FOPDT plant has < 90 deg).
  [[nodiscard]] std::vector<std::string> problems() const;
};

struct PiMarginTuning {
  FopdtModel model;          ///< as identified
  DeadTimePlant design_plant;  ///< the model with L + half a controller period (hold)
  PiGains gains;             ///< Kc (% per N), Ti (s)
  GainPhaseMargins margins;  ///< achieved on design_plant (exact solver)
  PiFeedControllerConfig config;  ///< `base` with kp, ki set and name "pi_gpm"
};

/// Throws std::invalid_argument for a bad spec or model (K <= 0, T <= 0, L < 0,
/// non-finite), a non-positive period, or when no stable PI controller meets
/// the specification (the message names the spec and the model).
/// The sample-and-hold of a controller stepping every `controller_period_s`
/// acts as an extra dead time of half a period; it is added to L for design.
[[nodiscard]] PiMarginTuning tune_pi_from_margins(const FopdtModel& model, const PiMarginSpec& spec,
                                                  double controller_period_s,
                                                  const PiFeedControllerConfig& base);

}  // namespace cncfnn::core
