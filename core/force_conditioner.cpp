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
  if (config.max_window_samples < 1) {
    throw std::invalid_argument("ForceConditioner: max_window_samples must be >= 1");
  }
  const auto n = static_cast<std::size_t>(config.max_window_samples);
  time_s_.assign(n, 0.0);
  value_.assign(n, 0.0);
  max_queue_.assign(n, 0);
  reset();
}

double ForceConditioner::tooth_period_s(double spindle_rpm, int teeth) noexcept {
  return 60.0 / (spindle_rpm * teeth);
}

bool ForceConditioner::set_tooth_period_s(double tooth_period_s) noexcept {
  if (!(tooth_period_s > 0.0) || !std::isfinite(tooth_period_s)) return false;
  config_.tooth_period_s = tooth_period_s;
  reset();
  return true;
}

void ForceConditioner::reset() noexcept {
  value_n_ = 0.0;
  t_s_ = 0.0;
  samples_ = 0;
  head_ = tail_ = max_head_ = max_tail_ = 0;
  window_sum_ = 0.0;
  periods_ = 0;
  next_boundary_s_ = config_.tooth_period_s;
  period_value_n_ = 0.0;
}

std::uint64_t ForceConditioner::updates() const noexcept {
  return config_.mode == ConditioningMode::kLowPass ? samples_ : periods_;
}

double ForceConditioner::period_value_n() const noexcept {
  return config_.mode == ConditioningMode::kLowPass ? value_n_ : period_value_n_;
}

bool ForceConditioner::ready() const noexcept {
  if (config_.mode == ConditioningMode::kLowPass) return samples_ > 0;
  return samples_ > 0 && t_s_ >= config_.tooth_period_s * (1.0 - 1e-9);
}

void ForceConditioner::pop_oldest() noexcept {
  const std::size_t n = time_s_.size();
  window_sum_ -= value_[head_ % n];
  if (max_head_ < max_tail_ && max_queue_[max_head_ % n] == head_) ++max_head_;
  ++head_;
}

void ForceConditioner::push_window(double r) noexcept {
  const std::size_t n = time_s_.size();
  if (tail_ - head_ == n) {
    pop_oldest();
    ++overflowed_;
  }
  time_s_[tail_ % n] = t_s_;
  value_[tail_ % n] = r;
  window_sum_ += r;
  while (max_head_ < max_tail_ && value_[max_queue_[(max_tail_ - 1) % n] % n] <= r) --max_tail_;
  max_queue_[max_tail_ % n] = tail_;
  ++max_tail_;
  ++tail_;
  // Keep samples newer than one period (tolerance for summed dt round-off).
  const double oldest_allowed = t_s_ - config_.tooth_period_s * (1.0 - 1e-9);
  while (tail_ - head_ > 1 && time_s_[head_ % n] <= oldest_allowed) pop_oldest();
}

void ForceConditioner::add(double fx_n, double fy_n, double dt_s) noexcept {
  if (!std::isfinite(fx_n) || !std::isfinite(fy_n) || !std::isfinite(dt_s) || dt_s < 0.0) {
    ++rejected_;
    return;
  }
  const double r = std::hypot(fx_n, fy_n);
  t_s_ += dt_s;  // each sample stands for the dt before it
  ++samples_;
  if (config_.mode == ConditioningMode::kLowPass) {
    if (dt_s != last_dt_s_) {
      alpha_ = 1.0 - std::exp(-2.0 * std::numbers::pi * config_.lowpass_cutoff_hz * dt_s);
      last_dt_s_ = dt_s;
    }
    value_n_ = samples_ == 1 ? r : value_n_ + alpha_ * (r - value_n_);
    return;
  }
  push_window(r);
  const std::size_t n = time_s_.size();
  value_n_ = config_.mode == ConditioningMode::kToothPeak ? value_[max_queue_[max_head_ % n] % n]
                                                          : window_sum_ / static_cast<double>(tail_ - head_);
  // At a period boundary the window holds exactly the period just completed.
  const double tolerance_s = config_.tooth_period_s * 1e-9;  // summed dt round-off
  if (t_s_ >= next_boundary_s_ - tolerance_s) {
    period_value_n_ = value_n_;
    ++periods_;
    while (next_boundary_s_ <= t_s_ + tolerance_s) next_boundary_s_ += config_.tooth_period_s;
  }
}

}  // namespace cncfnn::core
