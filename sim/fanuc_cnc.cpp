#include "sim/fanuc_cnc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cncfnn::sim {

FanucCnc::FanucCnc(const FanucCncParams& params, double dt_s)
    : params_(params),
      dt_s_(dt_s),
      g012_(g012_from_percent(params.initial_override_pct)),
      applied_override_pct_(std::clamp(params.initial_override_pct, 0, 254)),
      position_mm_(params.path_start_mm),
      g030_(g030_from_percent(params.spindle.initial_override_pct)),
      applied_spindle_override_pct_(std::clamp(params.spindle.initial_override_pct, 0, 254)),
      spindle_lag_rpm_(commanded_spindle_rpm()),
      spindle_rpm_(spindle_lag_rpm_) {
  if (!(dt_s > 0.0) || !(params.pmc_scan_s >= dt_s) || !(params.drive_time_constant_s > 0.0) ||
      !(params.drive_dead_time_s >= 0.0) || !(params.drive_accel_limit_mm_per_s2 > 0.0) ||
      !(params.path_end_mm > params.path_start_mm) || !(params.programmed_feed_mm_per_min >= 0.0)) {
    throw std::invalid_argument("FanucCnc: inconsistent parameters");
  }
  if (!(params.spindle.programmed_rpm > 0.0) || !(params.spindle.drive_time_constant_s > 0.0) ||
      !(params.spindle.accel_limit_rpm_per_s > 0.0)) {
    throw std::invalid_argument("FanucCnc: spindle programmed_rpm, drive_time_constant_s, accel_limit must be > 0");
  }
  spindle_alpha_ = 1.0 - std::exp(-dt_s / params.spindle.drive_time_constant_s);
  steps_per_scan_ = static_cast<std::uint64_t>(std::llround(params.pmc_scan_s / dt_s));
  lag_alpha_ = 1.0 - std::exp(-dt_s / params.drive_time_constant_s);
  delay_line_.assign(static_cast<std::size_t>(std::llround(params.drive_dead_time_s / dt_s)) + 1, 0.0);
}

std::uint8_t FanucCnc::g012_from_percent(int percent) noexcept {
  return static_cast<std::uint8_t>(255 - std::clamp(percent, 0, 254));
}

int FanucCnc::percent_from_g012(std::uint8_t g012) noexcept {
  const int percent = 255 - static_cast<int>(g012);
  return percent > 254 ? 0 : percent;
}

std::uint8_t FanucCnc::g030_from_percent(int percent) noexcept {
  return static_cast<std::uint8_t>(std::clamp(percent, 0, 254));
}

int FanucCnc::percent_from_g030(std::uint8_t g030) noexcept { return std::min(static_cast<int>(g030), 254); }

double FanucCnc::commanded_spindle_rpm() const noexcept {
  // pct / 100.0 first: at 100 % the product is exactly S, so a run that never
  // touches G030 turns the spindle at exactly the programmed speed.
  return params_.spindle.programmed_rpm * (applied_spindle_override_pct_ / 100.0);
}

double FanucCnc::commanded_feed_mm_per_min() const noexcept {
  if (!cycle_running_ || feed_hold_) return 0.0;
  return params_.programmed_feed_mm_per_min * applied_override_pct_ / 100.0;
}

void FanucCnc::step() noexcept {
  // The ladder scan at the start of each scan period latches the signals.
  if (steps_ % steps_per_scan_ == 0) {
    applied_override_pct_ = percent_from_g012(g012_);
    feed_hold_ = feed_hold_request_;
    applied_spindle_override_pct_ = percent_from_g030(g030_);
    ++pmc_scans_;
  }
  ++steps_;
  spindle_lag_rpm_ += spindle_alpha_ * (commanded_spindle_rpm() - spindle_lag_rpm_);
  const double max_drpm = params_.spindle.accel_limit_rpm_per_s * dt_s_;
  spindle_rpm_ += std::clamp(spindle_lag_rpm_ - spindle_rpm_, -max_drpm, max_drpm);
  // Dead time: the drive sees the command of delay_line_.size() - 1 steps ago.
  delay_line_[delay_index_] = commanded_feed_mm_per_min() / 60.0;
  delay_index_ = (delay_index_ + 1) % delay_line_.size();
  const double delayed = delay_line_[delay_index_];
  lag_mm_per_s_ += lag_alpha_ * (delayed - lag_mm_per_s_);
  const double max_dv = params_.drive_accel_limit_mm_per_s2 * dt_s_;
  feed_mm_per_s_ += std::clamp(lag_mm_per_s_ - feed_mm_per_s_, -max_dv, max_dv);
  if (!cycle_running_) {
    feed_mm_per_s_ = 0.0;
    return;
  }
  position_mm_ += feed_mm_per_s_ * dt_s_;
  if (position_mm_ >= params_.path_end_mm) {
    position_mm_ = params_.path_end_mm;
    cycle_running_ = false;
    feed_mm_per_s_ = 0.0;
    machining_time_s_ = t_s();
  }
}

}  // namespace cncfnn::sim
