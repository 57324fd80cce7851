#include "sim/second_order_filter.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cncfnn::sim {

SecondOrderFilter::SecondOrderFilter(double natural_frequency_hz, double damping_ratio, double dt_s) {
  if (!(natural_frequency_hz > 0.0) || !(damping_ratio > 0.0 && damping_ratio < 1.0) || !(dt_s > 0.0)) {
    throw std::invalid_argument("SecondOrderFilter: need f_n > 0, 0 < zeta < 1, dt > 0");
  }
  const double wn = 2.0 * std::numbers::pi * natural_frequency_hz;
  const double sigma = damping_ratio * wn;
  const double wd = wn * std::sqrt(1.0 - damping_ratio * damping_ratio);
  const double e = std::exp(-sigma * dt_s);
  const double c = std::cos(wd * dt_s);
  const double s = std::sin(wd * dt_s);
  // Phi = exp(A dt) for A = [[0, 1], [-wn^2, -2 sigma]].
  phi11_ = e * (c + sigma / wd * s);
  phi12_ = e * s / wd;
  phi21_ = -wn * wn * e * s / wd;
  phi22_ = e * (c - sigma / wd * s);
  // Gamma = A^-1 (Phi - I) B with B = [0, wn^2]'.
  gamma1_ = -2.0 * sigma * phi12_ - (phi22_ - 1.0);
  gamma2_ = wn * wn * phi12_;
}

double SecondOrderFilter::step(double u) noexcept {
  const double x1 = phi11_ * x1_ + phi12_ * x2_ + gamma1_ * u;
  const double x2 = phi21_ * x1_ + phi22_ * x2_ + gamma2_ * u;
  x1_ = x1;
  x2_ = x2;
  return x1_;
}

void SecondOrderFilter::reset(double value) noexcept {
  x1_ = value;
  x2_ = 0.0;
}

}  // namespace cncfnn::sim
