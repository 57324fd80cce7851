#pragma once
// Turns the raw dynamometer samples into the one force the controller
// regulates: the resultant in the cutting plane, r = sqrt(fx^2 + fy^2),
// reduced per tooth period (peak or mean) or low-passed. The same code runs
// in the simulator and in the daemon.
//
// Modes:
//   kToothPeak  maximum of r over each tooth period (60 / (rpm * teeth));
//               the value updates once per period (a step in force shows
//               after at most two periods). What an operator reads as "the
//               cutting force" and what the paper's 750 N refers to.
//   kToothMean  mean of r over each tooth period: removes the tooth ripple
//               exactly for a steady cut; lower than the peak.
//   kLowPass    first-order low-pass of r with the given cutoff, updated at
//               every sample (exact discretisation for each sample's dt).
// Non-finite samples are skipped and counted (the supervisor decides what
// a bad sensor means). dt is explicit; no allocation; noexcept after construction.

#include <cstdint>

namespace cncfnn::core {

enum class ConditioningMode : std::uint8_t {
  kToothPeak = 0,
  kToothMean = 1,
  kLowPass = 2,
};

struct ForceConditionerConfig {
  ConditioningMode mode = ConditioningMode::kToothPeak;
  double tooth_period_s = 0.025;   ///< 60 / (rpm * teeth); 25 ms at 1200 rpm, 2 teeth
  double lowpass_cutoff_hz = 10.0; ///< kLowPass only
};

class ForceConditioner {
 public:
  /// Throws std::invalid_argument for a non-positive period or cutoff.
  explicit ForceConditioner(const ForceConditionerConfig& config);

  /// Tooth period of a cutter: 60 / (rpm * teeth) seconds.
  [[nodiscard]] static double tooth_period_s(double spindle_rpm, int teeth) noexcept;

  /// Forget everything (new cut, after a fault).
  void reset() noexcept;
  /// One sample, taken dt_s after the previous one.
  void add(double fx_n, double fy_n, double dt_s) noexcept;

  /// Latest conditioned force (0 before the first update).
  [[nodiscard]] double force_n() const noexcept { return value_n_; }
  /// True once at least one value is available.
  [[nodiscard]] bool ready() const noexcept { return updates_ > 0; }
  /// Number of value updates so far (per window, or per sample in kLowPass).
  [[nodiscard]] std::uint64_t updates() const noexcept { return updates_; }
  /// Samples skipped because fx or fy was NaN or infinite.
  [[nodiscard]] std::uint64_t rejected_samples() const noexcept { return rejected_; }
  [[nodiscard]] const ForceConditionerConfig& config() const noexcept { return config_; }

 private:
  ForceConditionerConfig config_;
  double value_n_ = 0.0;
  std::uint64_t updates_ = 0;
  std::uint64_t rejected_ = 0;
  // window state
  double window_elapsed_s_ = 0.0;
  double window_max_n_ = 0.0;
  double window_sum_n_ = 0.0;
  std::uint64_t window_count_ = 0;
  // low-pass state
  double last_dt_s_ = -1.0;
  double alpha_ = 0.0;
};

}  // namespace cncfnn::core
