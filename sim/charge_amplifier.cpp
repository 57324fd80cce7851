#include "sim/charge_amplifier.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cncfnn::sim {

ChargeAmplifier::ChargeAmplifier(const ChargeAmplifierParams& params, double dial_x_pc_per_n, double dial_y_pc_per_n,
                                 double dial_z_pc_per_n, double dt_s)
    : params_(params),
      dial_x_(dial_x_pc_per_n),
      dial_y_(dial_y_pc_per_n),
      dial_z_(dial_z_pc_per_n),
      dt_s_(dt_s),
      lp_x_(params.lowpass_cutoff_hz, std::numbers::sqrt2 / 2.0, dt_s),
      lp_y_(params.lowpass_cutoff_hz, std::numbers::sqrt2 / 2.0, dt_s),
      lp_z_(params.lowpass_cutoff_hz, std::numbers::sqrt2 / 2.0, dt_s) {}

double ChargeAmplifier::channel(double q_pc, double dial_pc_per_n, double scale_n_per_v, SecondOrderFilter& lp,
                                Rng& rng) noexcept {
  const double v = -(q_pc + drift_pc_) / (dial_pc_per_n * scale_n_per_v);
  const double noise_v = params_.noise_n_rms / scale_n_per_v * rng.normal();
  const double out = lp.step(v) + noise_v;
  return std::clamp(out, -params_.output_limit_v, params_.output_limit_v);
}

AmplifierOutput ChargeAmplifier::step(const DynamometerCharge& q, Rng& rng) noexcept {
  drift_pc_ += params_.drift_pc_per_s * dt_s_;
  AmplifierOutput out;
  out.vx_v = channel(q.qx_pc, dial_x_, params_.scale_xy_n_per_v, lp_x_, rng);
  out.vy_v = channel(q.qy_pc, dial_y_, params_.scale_xy_n_per_v, lp_y_, rng);
  out.vz_v = channel(q.qz_pc, dial_z_, params_.scale_z_n_per_v, lp_z_, rng);
  return out;
}

}  // namespace cncfnn::sim
