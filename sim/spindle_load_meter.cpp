#include "sim/spindle_load_meter.hpp"

#include <cmath>
#include <stdexcept>

namespace cncfnn::sim {

SpindleLoadMeter::SpindleLoadMeter(const SpindleLoadMeterParams& params, double dt_s, std::uint64_t seed)
    : params_(params), alpha_(0.0), rng_(seed) {
  if (!(dt_s > 0.0) || !(params.time_constant_s > 0.0) || !(params.noise_w_rms >= 0.0)) {
    throw std::invalid_argument("SpindleLoadMeter: need dt > 0, time_constant_s > 0, noise_w_rms >= 0");
  }
  alpha_ = 1.0 - std::exp(-dt_s / params.time_constant_s);
}

double SpindleLoadMeter::step(double true_power_w) noexcept {
  filtered_w_ += alpha_ * (true_power_w - filtered_w_);
  reading_w_ = filtered_w_ + params_.noise_w_rms * rng_.normal();
  return reading_w_;
}

}  // namespace cncfnn::sim
