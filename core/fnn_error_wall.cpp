#include "core/fnn_error_wall.hpp"

#include <cmath>

namespace cncfnn::core {

double error_behind_wall(double error_n, double reference_n, double wall_fraction, double gain) noexcept {
  const double band = wall_fraction * std::abs(reference_n);
  const double excess = std::abs(error_n) - band;
  if (!(excess > 0.0)) return error_n;  // inside the band (and NaN passes through unchanged)
  return error_n + std::copysign(gain * excess, error_n);
}

double error_wall_slope(double error_n, double reference_n, double wall_fraction, double gain) noexcept {
  const double band = wall_fraction * std::abs(reference_n);
  return std::abs(error_n) < band ? 1.0 : 1.0 + gain;
}

}  // namespace cncfnn::core
