#pragma once
// Kistler 9257A three-component table dynamometer: quartz, charge output.
// Datasheet figures (Kistler 9257A): sensitivity about -7.5 pC/N in x and y,
// about -3.7 pC/N in z; measuring range +-5 kN in x and y, -5..10 kN in z.
// Mounted with a workpiece its first structural mode drops to about 2 kHz,
// lightly damped; modelled per axis as a unity-gain second-order system
// between the cutting force and the force the quartz stacks see.

#include <type_traits>
#include "sim/milling_force_model.hpp"
#include "sim/second_order_filter.hpp"

namespace cncfnn::sim {

struct DynamometerParams {
  double sensitivity_x_pc_per_n = -7.5;
  double sensitivity_y_pc_per_n = -7.5;
  double sensitivity_z_pc_per_n = -3.7;
  double range_xy_n = 5000.0;       ///< |Fx|, |Fy| limit of the measuring range
  double range_z_min_n = -5000.0;
  double range_z_max_n = 10000.0;
  double natural_frequency_hz = 2000.0;
  double damping_ratio = 0.05;
};

/// Charge at the three outputs.
struct DynamometerCharge {
  double qx_pc = 0.0;
  double qy_pc = 0.0;
  double qz_pc = 0.0;
  bool over_range = false;  ///< the force left the measuring range this step
};
static_assert(std::is_trivially_copyable_v<DynamometerCharge>);

class Dynamometer {
 public:
  Dynamometer(const DynamometerParams& params, double dt_s);
  /// One step with the cutting force held over dt. No allocation.
  DynamometerCharge step(const CuttingForce& force) noexcept;
  [[nodiscard]] const DynamometerParams& params() const noexcept { return params_; }

 private:
  DynamometerParams params_;
  SecondOrderFilter mode_x_;
  SecondOrderFilter mode_y_;
  SecondOrderFilter mode_z_;
};

}  // namespace cncfnn::sim
