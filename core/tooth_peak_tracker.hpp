#pragma once
// Peak of the cutting-plane resultant over consecutive, non-overlapping
// tooth periods: one value per tooth, for the supervisor's breakage check
// (the controller's conditioner is a sliding window and has no tooth events).
// Non-finite samples are skipped. No allocation.

#include <algorithm>
#include <cmath>

namespace cncfnn::core {

class ToothPeakTracker {
 public:
  explicit ToothPeakTracker(double tooth_period_s) noexcept : period_s_(tooth_period_s) {}

  /// One sample dt_s after the previous; true when a tooth period completed
  /// (its peak is then peak_n()).
  bool add(double fx_n, double fy_n, double dt_s) noexcept {
    const double r = std::hypot(fx_n, fy_n);
    if (std::isfinite(r)) window_max_n_ = std::max(window_max_n_, r);
    elapsed_s_ += dt_s;
    if (elapsed_s_ < period_s_) return false;
    elapsed_s_ -= period_s_;
    peak_n_ = window_max_n_;
    window_max_n_ = 0.0;
    return true;
  }
  [[nodiscard]] double peak_n() const noexcept { return peak_n_; }
  /// Another cutter (a tool change): the new period from the next sample on,
  /// the tooth in progress dropped.
  void set_period_s(double tooth_period_s) noexcept {
    period_s_ = tooth_period_s;
    restart();
  }
  /// A gap in the samples (lost samples, a stall): the peak of the tooth
  /// spanning it is unknown, so that tooth is dropped, never reported (its
  /// low partial peak would read as a collapse); the next add() starts a new one.
  void restart() noexcept {
    elapsed_s_ = 0.0;
    window_max_n_ = 0.0;
  }

 private:
  double period_s_;
  double elapsed_s_ = 0.0;
  double window_max_n_ = 0.0;
  double peak_n_ = 0.0;
};

}  // namespace cncfnn::core
