#include "sim/cut_static_response.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/milling_force_model.hpp"

namespace cncfnn::sim {

namespace {
constexpr int kAnglesPerRevolution = 1440;
}

CutResponse cut_response(const MachineConfig& machine, double axial_depth_mm, double radial_depth_mm, double feed_pct,
                         double spindle_pct) {
  if (!(feed_pct > 0.0) || !(spindle_pct > 0.0) || !(axial_depth_mm > 0.0)) {
    throw std::invalid_argument("cut_response: overrides and axial depth must be > 0");
  }
  const MillingForceModel model(machine.tool, machine.material, machine.milling_mode, axial_depth_mm,
                                machine.axial_disks);
  const double rpm = machine.spindle_rpm * spindle_pct / 100.0;
  const double feed_mm_per_s = machine.cnc.programmed_feed_mm_per_min * feed_pct / 100.0 / 60.0;
  const double c = feed_mm_per_s / (machine.tool.teeth * rpm / 60.0);
  CutResponse r;
  for (int k = 0; k < kAnglesPerRevolution; ++k) {
    const double theta = 2.0 * std::numbers::pi * k / kAnglesPerRevolution;
    const CuttingForce f = model.force_uniform(theta, c, axial_depth_mm, radial_depth_mm);
    r.peak_resultant_n = std::max(r.peak_resultant_n, std::hypot(f.fx_n, f.fy_n));
    r.mean_torque_n_m += f.torque_n_m / kAnglesPerRevolution;
  }
  r.mean_power_w = r.mean_torque_n_m * 2.0 * std::numbers::pi * rpm / 60.0;
  return r;
}

CutJacobian cut_jacobian(const MachineConfig& machine, double axial_depth_mm, double radial_depth_mm, double feed_pct,
                         double spindle_pct, double step_pct) {
  CutJacobian j;
  const double h = step_pct;
  const CutResponse fp = cut_response(machine, axial_depth_mm, radial_depth_mm, feed_pct + h, spindle_pct);
  const CutResponse fm = cut_response(machine, axial_depth_mm, radial_depth_mm, feed_pct - h, spindle_pct);
  const CutResponse sp = cut_response(machine, axial_depth_mm, radial_depth_mm, feed_pct, spindle_pct + h);
  const CutResponse sm = cut_response(machine, axial_depth_mm, radial_depth_mm, feed_pct, spindle_pct - h);
  j.force_n_per_pct[0] = (fp.peak_resultant_n - fm.peak_resultant_n) / (2.0 * h);
  j.force_n_per_pct[1] = (sp.peak_resultant_n - sm.peak_resultant_n) / (2.0 * h);
  j.power_w_per_pct[0] = (fp.mean_power_w - fm.mean_power_w) / (2.0 * h);
  j.power_w_per_pct[1] = (sp.mean_power_w - sm.mean_power_w) / (2.0 * h);
  return j;
}

}  // namespace cncfnn::sim
