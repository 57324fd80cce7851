#pragma once
// Three-channel charge amplifier (the paper's YE5850; Kistler 5011-like):
// the sensitivity dial is set to the dynamometer's |pC/N| per channel, the
// scale to N per volt, so out = -(charge + drift) / (dial * scale) volts
// (the amplifier inverts; the negative quartz sensitivity makes a positive
// force a positive voltage). Then a Butterworth low-pass, output noise
// (given in newtons rms at the input), and clipping at the output rails.

#include <type_traits>
#include "sim/dynamometer.hpp"
#include "sim/rng.hpp"
#include "sim/second_order_filter.hpp"

namespace cncfnn::sim {

struct ChargeAmplifierParams {
  double scale_xy_n_per_v = 200.0;  ///< x, y: newtons per volt of output
  double scale_z_n_per_v = 500.0;   ///< z: newtons per volt
  double output_limit_v = 10.0;     ///< output saturates at +-limit
  double lowpass_cutoff_hz = 1000.0;
  double noise_n_rms = 2.0;         ///< broadband output noise, in newtons rms
  double drift_pc_per_s = 0.03;     ///< charge drift (insulation leakage), same sign on all channels
};

/// Output voltages of the three channels.
struct AmplifierOutput {
  double vx_v = 0.0;
  double vy_v = 0.0;
  double vz_v = 0.0;
};
static_assert(std::is_trivially_copyable_v<AmplifierOutput>);

class ChargeAmplifier {
 public:
  /// `dial_*_pc_per_n` are the sensitivity settings (normally |sensor sensitivity|).
  ChargeAmplifier(const ChargeAmplifierParams& params, double dial_x_pc_per_n, double dial_y_pc_per_n,
                  double dial_z_pc_per_n, double dt_s);
  /// One step; `rng` supplies the noise. No allocation.
  AmplifierOutput step(const DynamometerCharge& q, Rng& rng) noexcept;

 private:
  double channel(double q_pc, double dial_pc_per_n, double scale_n_per_v, SecondOrderFilter& lp, Rng& rng) noexcept;

  ChargeAmplifierParams params_;
  double dial_x_, dial_y_, dial_z_;
  double dt_s_;
  double drift_pc_ = 0.0;
  SecondOrderFilter lp_x_;
  SecondOrderFilter lp_y_;
  SecondOrderFilter lp_z_;
};

}  // namespace cncfnn::sim
