#include "sim/dynamometer.hpp"

#include <cmath>

namespace cncfnn::sim {

Dynamometer::Dynamometer(const DynamometerParams& params, double dt_s)
    : params_(params),
      mode_x_(params.natural_frequency_hz, params.damping_ratio, dt_s),
      mode_y_(params.natural_frequency_hz, params.damping_ratio, dt_s),
      mode_z_(params.natural_frequency_hz, params.damping_ratio, dt_s) {}

DynamometerCharge Dynamometer::step(const CuttingForce& force) noexcept {
  const double fx = mode_x_.step(force.fx_n);
  const double fy = mode_y_.step(force.fy_n);
  const double fz = mode_z_.step(force.fz_n);
  DynamometerCharge q;
  q.qx_pc = params_.sensitivity_x_pc_per_n * fx;
  q.qy_pc = params_.sensitivity_y_pc_per_n * fy;
  q.qz_pc = params_.sensitivity_z_pc_per_n * fz;
  q.over_range = std::abs(fx) > params_.range_xy_n || std::abs(fy) > params_.range_xy_n ||
                 fz < params_.range_z_min_n || fz > params_.range_z_max_n;
  return q;
}

}  // namespace cncfnn::sim
