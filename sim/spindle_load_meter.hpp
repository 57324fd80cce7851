#pragma once
// Spindle load meter: the spindle amplifier's load output (FANUC: the LM
// analog output, or the load read over the PMC window) as the controller
// sees it. The drive estimates the motor's output power from its torque
// current and speed and filters it; here a first-order lag of the true
// cutting power plus white noise on the reading. Stepped at the A/D scan
// rate with an explicit dt; own random stream (the force instruments'
// stream is untouched); no allocation.

#include "sim/rng.hpp"

namespace cncfnn::sim {

struct SpindleLoadMeterParams {
  double time_constant_s = 0.1;  ///< the drive's load filter (0.05-0.2 s on spindle amplifiers)
  double noise_w_rms = 20.0;     ///< reading noise (about 0.4 % of a 5.5 kW rating)
};

class SpindleLoadMeter {
 public:
  /// Throws std::invalid_argument for dt, time constant <= 0 or negative noise.
  SpindleLoadMeter(const SpindleLoadMeterParams& params, double dt_s, std::uint64_t seed);

  /// One scan with the true power over it; returns the reading.
  double step(double true_power_w) noexcept;
  [[nodiscard]] double reading_w() const noexcept { return reading_w_; }

 private:
  SpindleLoadMeterParams params_;
  double alpha_;
  double filtered_w_ = 0.0;
  double reading_w_ = 0.0;
  Rng rng_;
};

}  // namespace cncfnn::sim
