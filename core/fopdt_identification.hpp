#pragma once
#include <span>

namespace cncfnn::core {

/// First-order-plus-dead-time model K e^{-L s} / (1 + T s).
struct FopdtModel {
  double gain = 0.0;             ///< output units per input unit
  double time_constant_s = 0.0;  ///< T > 0
  double dead_time_s = 0.0;      ///< L >= 0
};

struct FopdtFit {
  FopdtModel model;
  double rms_error = 0.0;  ///< of the fitted step response, output units
  int iterations = 0;      ///< Levenberg-Marquardt iterations used
};

/// Fits K, T, L to a step response: the input steps by `input_step` at t = 0
/// from a steady state with output `initial_output`; the model response is
///   y(t) = y0 + K du (1 - exp(-(t - L) / T)) for t > L, y0 before.
/// Start: the two-point method (28.3 % and 63.2 % of the final change, the
/// final value being the mean of the last tenth of the samples), then
/// Levenberg-Marquardt on the sum of squared errors with L kept >= 0 and T > 0.
/// Throws std::invalid_argument for: fewer than 8 samples, size mismatch,
/// non-finite values, times not strictly increasing or starting below 0,
/// input_step == 0, or a response that never leaves y0.
[[nodiscard]] FopdtFit identify_fopdt(std::span<const double> t_s, std::span<const double> y,
                                      double input_step, double initial_output);

/// The model's step response at t (for checks and plots).
[[nodiscard]] double fopdt_step_response(const FopdtModel& m, double t_s, double input_step,
                                         double initial_output) noexcept;

}  // namespace cncfnn::core
