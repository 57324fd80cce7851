#include "core/force_conditioner.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cncfnn::core {

ForceConditioner::ForceConditioner(const ForceConditionerConfig& config) : config_(config) {
  if (!(config.tooth_period_s > 0.0) || !std::isfinite(config.tooth_period_s)) {
    throw std::invalid_argument("ForceConditioner: tooth_period_s must be > 0");
  }
  if (config.mode == ConditioningMode::kLowPass && !(config.lowpass_cutoff_hz > 0.0)) {
    throw std::invalid_argument("ForceConditioner: lowpass_cutoff_hz must be > 0");
  }
}

double ForceConditioner::tooth_period_s(double spindle_rpm, int teeth) noexcept {
  return 60.0 / (spindle_rpm * teeth);
}

void ForceConditioner::reset() noexcept {
  value_n_ = 0.0;
  updates_ = 0;
  window_elapsed_s_ = 0.0;
  window_max_n_ = 0.0;
  window_sum_n_ = 0.0;
  window_count_ = 0;
}

void ForceConditioner::add(double fx_n, double fy_n, double dt_s) noexcept {
  if (!std::isfinite(fx_n) || !std::isfinite(fy_n) || !std::isfinite(dt_s) || dt_s < 0.0) {
    ++rejected_;
    return;
  }
  const double r = std::hypot(fx_n, fy_n);
  if (config_.mode == ConditioningMode::kLowPass) {
    if (dt_s != last_dt_s_) {
      alpha_ = 1.0 - std::exp(-2.0 * std::numbers::pi * config_.lowpass_cutoff_hz * dt_s);
      last_dt_s_ = dt_s;
    }
    value_n_ = updates_ == 0 ? r : value_n_ + alpha_ * (r - value_n_);
    ++updates_;
    return;
  }
  window_elapsed_s_ += dt_s;
  window_max_n_ = window_count_ == 0 ? r : std::max(window_max_n_, r);
  window_sum_n_ += r;
  ++window_count_;
  // A window closes when its time is used up (tolerance for summed dt round-off).
  if (window_elapsed_s_ >= config_.tooth_period_s * (1.0 - 1e-9)) {
    value_n_ = config_.mode == ConditioningMode::kToothPeak ? window_max_n_
                                                            : window_sum_n_ / static_cast<double>(window_count_);
    ++updates_;
    window_elapsed_s_ = std::max(0.0, window_elapsed_s_ - config_.tooth_period_s);
    window_sum_n_ = 0.0;
    window_count_ = 0;
  }
}

}  // namespace cncfnn::core
