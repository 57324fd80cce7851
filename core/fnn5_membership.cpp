#include "core/fnn5_membership.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

// Component offset in units of sigma: -2 ... +2 over N components.
double offset(int k, int count) noexcept { return -2.0 + 4.0 * k / (count - 1); }

void check_shape(double centre, double sigma, int components, double ratio) {
  if (!std::isfinite(centre)) {
    throw std::invalid_argument("Fnn5Membership: centre must be finite");
  }
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    throw std::invalid_argument("Fnn5Membership: sigma = " + std::to_string(sigma) +
                                ": must be finite and > 0");
  }
  if (components < 2 || components > Fnn5Membership::kMaxComponents) {
    throw std::invalid_argument("Fnn5Membership: components = " + std::to_string(components) +
                                ": must be in [2, " +
                                std::to_string(Fnn5Membership::kMaxComponents) + "]");
  }
  if (!(ratio > 0.0) || !std::isfinite(ratio)) {
    throw std::invalid_argument("Fnn5Membership: component_sigma_ratio = " +
                                std::to_string(ratio) + ": must be finite and > 0");
  }
}

// Grid density for extrema(): 8 cells per component spacing. The components
// are ratio * sigma wide, so no feature of raw() is narrower than a few cells.
constexpr int kCellsPerComponent = 8;

}  // namespace

Fnn5Membership::Fnn5Membership(double centre, double sigma, int components,
                               double component_sigma_ratio)
    : centre_(centre), sigma_(sigma), ratio_(component_sigma_ratio), count_(components) {
  check_shape(centre, sigma, components, component_sigma_ratio);
  // The fit is scale free: in t = (x - centre) / sigma fit exp(-t^2) on [-2, 2]
  // by sum_k w_k exp(-(t - a_k)^2 / r^2). Fixed-capacity matrices: no heap.
  using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxComponents,
                             kMaxComponents>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxComponents, 1>;
  Gram gram = Gram::Zero(count_, count_);
  Vec rhs = Vec::Zero(count_);
  Vec basis(count_);
  constexpr int kFitPoints = 401;
  const double r2 = ratio_ * ratio_;
  for (int p = 0; p < kFitPoints; ++p) {
    const double t = -2.0 + 4.0 * p / (kFitPoints - 1);
    for (int k = 0; k < count_; ++k) {
      const double d = t - offset(k, count_);
      basis(k) = std::exp(-d * d / r2);
    }
    gram.noalias() += basis * basis.transpose();
    rhs += basis * std::exp(-t * t);
  }
  // Tiny ridge: neighbouring components overlap, the Gram matrix is poorly
  // conditioned, and the minimum-norm-ish weights generalise better.
  gram.diagonal().array() += 1e-10 * gram.trace() / count_;
  const Vec w = gram.ldlt().solve(rhs);
  for (int k = 0; k < count_; ++k) {
    weights_[static_cast<std::size_t>(k)] = w(k);
  }
}

Fnn5Membership::Fnn5Membership(double centre, double sigma, double component_sigma_ratio,
                               std::span<const double> weights, double zeta)
    : centre_(centre),
      sigma_(sigma),
      ratio_(component_sigma_ratio),
      zeta_(zeta),
      count_(static_cast<int>(weights.size())) {
  check_shape(centre, sigma, count_, component_sigma_ratio);
  if (!std::isfinite(zeta)) {
    throw std::invalid_argument("Fnn5Membership: zeta must be finite");
  }
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (!std::isfinite(weights[k])) {
      throw std::invalid_argument("Fnn5Membership: weight " + std::to_string(k) +
                                  " must be finite");
    }
    weights_[k] = weights[k];
  }
}

double Fnn5Membership::component_centre(int k) const noexcept {
  return centre_ + sigma_ * offset(k, count_);
}

double Fnn5Membership::raw(double x) const noexcept {
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  double sum = zeta_;
  for (int k = 0; k < count_; ++k) {
    const double d = x - component_centre(k);
    sum += weights_[static_cast<std::size_t>(k)] * std::exp(-d * d * inv_s2);
  }
  return sum;
}

double Fnn5Membership::raw_derivative(double x) const noexcept {
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  double sum = 0.0;
  for (int k = 0; k < count_; ++k) {
    const double d = x - component_centre(k);
    sum += weights_[static_cast<std::size_t>(k)] * (-2.0 * d * inv_s2) * std::exp(-d * d * inv_s2);
  }
  return sum;
}

double Fnn5Membership::raw_second_derivative(double x) const noexcept {
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  double sum = 0.0;
  for (int k = 0; k < count_; ++k) {
    const double d = x - component_centre(k);
    sum += weights_[static_cast<std::size_t>(k)] * (4.0 * d * d * inv_s2 * inv_s2 - 2.0 * inv_s2) *
           std::exp(-d * d * inv_s2);
  }
  return sum;
}

// raw(x) and raw'(x) (or raw' and raw'') from one exp per component; the same
// arithmetic as raw(), raw_derivative() and raw_second_derivative().
void Fnn5Membership::raw_and_derivative(double x, double& value, double& slope) const noexcept {
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  double sum = zeta_, dsum = 0.0;
  for (int k = 0; k < count_; ++k) {
    const double d = x - component_centre(k);
    const double g = std::exp(-d * d * inv_s2);
    const double w = weights_[static_cast<std::size_t>(k)];
    sum += w * g;
    dsum += w * (-2.0 * d * inv_s2) * g;
  }
  value = sum;
  slope = dsum;
}

void Fnn5Membership::derivatives(double x, double& first, double& second) const noexcept {
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  double d1 = 0.0, d2 = 0.0;
  for (int k = 0; k < count_; ++k) {
    const double d = x - component_centre(k);
    const double g = std::exp(-d * d * inv_s2);
    const double w = weights_[static_cast<std::size_t>(k)];
    d1 += w * (-2.0 * d * inv_s2) * g;
    d2 += w * (4.0 * d * d * inv_s2 * inv_s2 - 2.0 * inv_s2) * g;
  }
  first = d1;
  second = d2;
}

bool Fnn5Membership::clamped(double x, double value) const noexcept {
  const bool outside = x < lower() || x > upper();
  return outside && (value < 0.0 || value > 1.0);
}

double Fnn5Membership::unclamped_value(double x) const noexcept {
  if (form_ == Fnn5Form::kExpansion) {
    return raw(x);
  }
  const double lo = raw(centre_ + sigma_ * t_lo_);
  const double range = raw(centre_ + sigma_ * t_hi_) - lo;
  return range > 0.0 ? (raw(x) - lo) / range : 0.0;
}

double Fnn5Membership::value(double x) const noexcept {
  const double v = unclamped_value(x);
  return clamped(x, v) ? std::clamp(v, 0.0, 1.0) : v;
}

double Fnn5Membership::derivative(double x) const noexcept {
  const double v = unclamped_value(x);
  if (clamped(x, v)) {
    return 0.0;
  }
  if (form_ == Fnn5Form::kExpansion) {
    return raw_derivative(x);
  }
  const double range = raw(centre_ + sigma_ * t_hi_) - raw(centre_ + sigma_ * t_lo_);
  return range > 0.0 ? raw_derivative(x) / range : 0.0;
}

void Fnn5Membership::gradient(double x, Fnn5Gradient& out) const noexcept {
  out.d_centre = 0.0;
  out.d_sigma = 0.0;
  out.d_zeta = 0.0;
  for (int k = 0; k < count_; ++k) {
    out.d_weights[static_cast<std::size_t>(k)] = 0.0;
  }
  const double v = unclamped_value(x);
  if (clamped(x, v)) {
    return;
  }
  double range = 1.0;
  if (form_ == Fnn5Form::kNormalised) {
    range = raw(centre_ + sigma_ * t_hi_) - raw(centre_ + sigma_ * t_lo_);
    if (!(range > 0.0)) {
      return;
    }
  } else {
    out.d_zeta = 1.0;
  }
  // g_k = exp(-u^2 / (r sigma)^2), u = x - centre - sigma a_k. In the
  // normalised form e(x_lo), e(x_hi) depend on the weights only (x_lo, x_hi
  // move with centre and sigma).
  const double s = component_sigma();
  const double inv_s2 = 1.0 / (s * s);
  const double r2 = ratio_ * ratio_;
  for (int k = 0; k < count_; ++k) {
    const double a = offset(k, count_);
    const double u = x - centre_ - sigma_ * a;
    const double g = std::exp(-u * u * inv_s2);
    const double w = weights_[static_cast<std::size_t>(k)];
    double dw = g;
    if (form_ == Fnn5Form::kNormalised) {
      const double g_lo = std::exp(-(t_lo_ - a) * (t_lo_ - a) / r2);
      const double g_hi = std::exp(-(t_hi_ - a) * (t_hi_ - a) / r2);
      dw = (g - g_lo - v * (g_hi - g_lo)) / range;
    }
    out.d_weights[static_cast<std::size_t>(k)] = dw;
    out.d_centre += w * g * 2.0 * u * inv_s2 / range;
    // d/dsigma of -u^2 / (r^2 sigma^2) = 2 u a / (r sigma)^2 + 2 u^2 / (r^2 sigma^3).
    out.d_sigma += w * g * (2.0 * u * a * inv_s2 + 2.0 * u * u * inv_s2 / sigma_) / range;
  }
}

void Fnn5Membership::set_form(Fnn5Form form) noexcept {
  form_ = form;
  if (form_ == Fnn5Form::kNormalised) {
    locate_extrema(lower(), upper());
  }
}

void Fnn5Membership::locate_extrema(double from, double to) noexcept {
  const Extrema e = extrema(from, to);
  t_lo_ = (e.min_x - centre_) / sigma_;
  t_hi_ = (e.max_x - centre_) / sigma_;
}

Fnn5Membership::Extrema Fnn5Membership::extrema(double from, double to) const noexcept {
  double lo = std::max(from, lower());
  double hi = std::min(to, upper());
  if (!(lo < hi)) {
    lo = lower();
    hi = upper();
  }
  // Cells no wider than an eighth of a component's sigma, so each bump of
  // raw() spans several samples; every local extremum on the grid is refined.
  const int cells = std::max(kCellsPerComponent * (count_ - 1),
                             static_cast<int>(std::ceil(4.0 * kCellsPerComponent / ratio_)));
  const double step = (hi - lo) / cells;
  // Safeguarded Newton on raw'(x) = 0 inside [a, b] where raw' changes sign.
  auto stationary = [&](double a, double b, double x) {
    double fa = raw_derivative(a);
    for (int it = 0; it < 60; ++it) {
      double f = 0.0, df = 0.0;
      derivatives(x, f, df);
      if ((f < 0.0) == (fa < 0.0)) {
        a = x;
        fa = f;
      } else {
        b = x;
      }
      double next = (df != 0.0) ? x - f / df : 0.5 * (a + b);
      if (!(next > a && next < b)) {
        next = 0.5 * (a + b);
      }
      const bool done = std::abs(next - x) < 1e-15 * (1.0 + std::abs(x));
      x = next;
      if (done) {
        break;
      }
    }
    return x;
  };
  Extrema e{raw(lo), lo, raw(lo), lo};
  auto consider = [&e](double x, double v) {
    if (v < e.min_value) {
      e.min_value = v;
      e.min_x = x;
    }
    if (v > e.max_value) {
      e.max_value = v;
      e.max_x = x;
    }
  };
  consider(hi, raw(hi));
  double d_prev = raw_derivative(lo);
  for (int i = 1; i <= cells; ++i) {
    const double b = lo + step * i;
    double v = 0.0, d = 0.0;
    raw_and_derivative(b, v, d);
    if ((d_prev < 0.0) != (d < 0.0)) {
      const double a = b - step;
      const double x = stationary(a, b, 0.5 * (a + b));
      consider(x, raw(x));
    }
    consider(b, v);
    d_prev = d;
  }
  return e;
}

Fnn5NormaliseResult Fnn5Membership::normalise(Fnn5Normalisation mode, double from,
                                              double to) noexcept {
  if (form_ == Fnn5Form::kNormalised) {
    locate_extrema(from, to);  // kMinMax by construction; kContainUnit does not apply
    return {};
  }
  const Extrema e = extrema(from, to);
  double shift = e.min_value;
  double top = e.max_value;
  if (mode == Fnn5Normalisation::kContainUnit) {
    shift = std::min(shift, 0.0);
    top = std::max(top, 1.0);
    if (shift == 0.0 && top == 1.0) {
      return {};
    }
  }
  const double scale = top - shift;
  if (!(scale > 1e-12) || !std::isfinite(scale)) {
    return {};
  }
  for (int k = 0; k < count_; ++k) {
    weights_[static_cast<std::size_t>(k)] /= scale;
  }
  zeta_ = (zeta_ - shift) / scale;
  return {scale, shift, true};
}

}  // namespace cncfnn::core
