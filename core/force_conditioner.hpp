#pragma once
// Turns the raw dynamometer samples into the one force the controller
// regulates: the resultant in the cutting plane, r = sqrt(fx^2 + fy^2),
// taken over a sliding window of one tooth period (peak or mean), or
// low-passed. The same code runs in the simulator and in the daemon.
//
// Modes:
//   kToothPeak  maximum of r over the last tooth period (60 / (rpm * teeth)),
//               updated at every sample: what an operator reads as "the
//               cutting force" and what the paper's 750 N refers to. A force
//               step shows at once; a drop shows after one period.
//   kToothMean  mean of r over the last tooth period, every sample: removes
//               the tooth ripple of a steady cut exactly; lower than the peak.
//   kLowPass    first-order low-pass of r with the given cutoff, updated at
//               every sample (exact discretisation for each sample's dt).
// The window holds at most max_window_samples samples (sized at
// construction); beyond that the oldest fall out early and are counted.
// Non-finite samples are skipped and counted (the supervisor decides what a
// bad sensor means). dt is explicit; add() allocates nothing and is noexcept.

#include <cstdint>
#include <vector>

namespace cncfnn::core {

enum class ConditioningMode : std::uint8_t {
  kToothPeak = 0,
  kToothMean = 1,
  kLowPass = 2,
};

struct ForceConditionerConfig {
  ConditioningMode mode = ConditioningMode::kToothPeak;
  double tooth_period_s = 0.025;     ///< 60 / (rpm * teeth); 25 ms at 1200 rpm, 2 teeth
  double lowpass_cutoff_hz = 10.0;   ///< kLowPass only
  int max_window_samples = 4096;     ///< window capacity (>= samples per tooth period)
};

class ForceConditioner {
 public:
  /// Throws std::invalid_argument for a non-positive period, cutoff or capacity.
  explicit ForceConditioner(const ForceConditionerConfig& config);

  /// Tooth period of a cutter: 60 / (rpm * teeth) seconds.
  [[nodiscard]] static double tooth_period_s(double spindle_rpm, int teeth) noexcept;

  /// Forget everything (new cut, after a fault).
  void reset() noexcept;
  /// Another cutter (a tool change): the new tooth period, window forgotten.
  /// The capacity stays: the caller sizes it for the longest period it allows.
  /// False (nothing changed) for a period that is not finite and > 0.
  bool set_tooth_period_s(double tooth_period_s) noexcept;
  /// One sample, taken dt_s after the previous one.
  void add(double fx_n, double fy_n, double dt_s) noexcept;

  /// Latest conditioned force (0 before the first sample).
  [[nodiscard]] double force_n() const noexcept { return value_n_; }
  /// True once a whole tooth period (kLowPass: one sample) has been seen since reset.
  [[nodiscard]] bool ready() const noexcept;
  /// Samples accepted since reset.
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }
  /// Tooth periods completed since reset (kLowPass: samples). Changes once per
  /// period, for users that want one value per tooth (e.g. breakage detection).
  [[nodiscard]] std::uint64_t updates() const noexcept;
  /// The window value latched when the last tooth period completed: peak or
  /// mean of exactly that period (kLowPass: same as force_n()). 0 before the first.
  [[nodiscard]] double period_value_n() const noexcept;
  /// Samples skipped because fx, fy or dt was NaN or infinite.
  [[nodiscard]] std::uint64_t rejected_samples() const noexcept { return rejected_; }
  /// Samples that left the window early because it was full.
  [[nodiscard]] std::uint64_t overflowed_samples() const noexcept { return overflowed_; }
  [[nodiscard]] const ForceConditionerConfig& config() const noexcept { return config_; }

 private:
  void push_window(double r) noexcept;
  void pop_oldest() noexcept;

  ForceConditionerConfig config_;
  double value_n_ = 0.0;
  double t_s_ = 0.0;  // time of the newest sample since reset
  std::uint64_t samples_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t overflowed_ = 0;
  // Window ring: times and values; a second ring of indices keeps the
  // candidates for the maximum in decreasing order (monotonic queue).
  std::vector<double> time_s_;
  std::vector<double> value_;
  std::vector<std::uint64_t> max_queue_;
  std::uint64_t head_ = 0;  // absolute index of the oldest sample in the window
  std::uint64_t tail_ = 0;  // absolute index one past the newest
  std::uint64_t max_head_ = 0;
  std::uint64_t max_tail_ = 0;
  double window_sum_ = 0.0;
  std::uint64_t periods_ = 0;        // completed tooth periods since reset
  double next_boundary_s_ = 0.0;     // time at which the next period completes
  double period_value_n_ = 0.0;
  // low-pass state
  double last_dt_s_ = -1.0;
  double alpha_ = 0.0;
};

}  // namespace cncfnn::core
