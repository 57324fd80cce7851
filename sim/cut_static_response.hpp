#pragma once
// Steady-state response of a cut to the two overrides, from the force model
// alone (no dynamics, no instruments): the tooth-peak resultant in the
// cutting plane (what ForceConditioner kToothPeak reports in a steady cut)
// and the mean spindle power. Used to identify the nominal gains of the
// coupled experiment, as a short test cut would on the machine.

#include "sim/machine_model.hpp"

namespace cncfnn::sim {

struct CutResponse {
  double peak_resultant_n = 0.0;  ///< max over a revolution of sqrt(fx^2 + fy^2)
  double mean_power_w = 0.0;      ///< mean torque x omega
  double mean_torque_n_m = 0.0;
};

/// Response at one uniform depth, programmed feed x feed_pct, S x spindle_pct.
/// Throws std::invalid_argument on non-positive overrides.
[[nodiscard]] CutResponse cut_response(const MachineConfig& machine, double axial_depth_mm, double radial_depth_mm,
                                       double feed_pct, double spindle_pct);

/// d(peak, power) / d(feed_pct, spindle_pct) by central differences of +-step_pct:
/// row 0 force (N per %), row 1 power (W per %); columns feed, spindle.
struct CutJacobian {
  double force_n_per_pct[2] = {0.0, 0.0};
  double power_w_per_pct[2] = {0.0, 0.0};
};
[[nodiscard]] CutJacobian cut_jacobian(const MachineConfig& machine, double axial_depth_mm, double radial_depth_mm,
                                       double feed_pct, double spindle_pct, double step_pct = 2.0);

}  // namespace cncfnn::sim
