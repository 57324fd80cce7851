#include "core/fopdt_identification.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

constexpr int kMinSamples = 8;
constexpr int kMaxIterations = 200;

// Sum of squared errors and, if wanted, J'J and J'r for parameters (K, T, L).
double sse(const FopdtModel& m, std::span<const double> t, std::span<const double> y, double du,
           double y0, Eigen::Matrix3d* jtj, Eigen::Vector3d* jtr) {
  double s = 0.0;
  if (jtj) {
    jtj->setZero();
    jtr->setZero();
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = fopdt_step_response(m, t[i], du, y0) - y[i];
    s += r * r;
    if (jtj && t[i] > m.dead_time_s) {
      const double tau = t[i] - m.dead_time_s;
      const double e = std::exp(-tau / m.time_constant_s);
      const Eigen::Vector3d j(du * (1.0 - e),
                              -m.gain * du * e * tau / (m.time_constant_s * m.time_constant_s),
                              -m.gain * du * e / m.time_constant_s);
      *jtj += j * j.transpose();
      *jtr += j * r;
    }
  }
  return s;
}

double time_of_level(std::span<const double> t, std::span<const double> y, double y0, double level) {
  // First sample where the response has covered `level` of its change
  // (linear interpolation between samples).
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double a = (y[i - 1] - y0) - level;
    const double b = (y[i] - y0) - level;
    if ((a < 0.0) != (b < 0.0) || b == 0.0) {
      const double f = a == b ? 0.0 : a / (a - b);
      return t[i - 1] + f * (t[i] - t[i - 1]);
    }
  }
  return t.back();
}

}  // namespace

double fopdt_step_response(const FopdtModel& m, double t_s, double input_step,
                           double initial_output) noexcept {
  if (t_s <= m.dead_time_s) {
    return initial_output;
  }
  return initial_output +
         m.gain * input_step * (1.0 - std::exp(-(t_s - m.dead_time_s) / m.time_constant_s));
}

FopdtFit identify_fopdt(std::span<const double> t_s, std::span<const double> y, double input_step,
                        double initial_output) {
  if (t_s.size() != y.size()) {
    throw std::invalid_argument("identify_fopdt: " + std::to_string(t_s.size()) + " times but " +
                                std::to_string(y.size()) + " outputs");
  }
  if (t_s.size() < static_cast<std::size_t>(kMinSamples)) {
    throw std::invalid_argument("identify_fopdt: need at least 8 samples, got " +
                                std::to_string(t_s.size()));
  }
  if (!std::isfinite(input_step) || input_step == 0.0) {
    throw std::invalid_argument("identify_fopdt: input_step must be finite and != 0");
  }
  if (!std::isfinite(initial_output)) {
    throw std::invalid_argument("identify_fopdt: initial_output must be finite");
  }
  for (std::size_t i = 0; i < t_s.size(); ++i) {
    if (!std::isfinite(t_s[i]) || !std::isfinite(y[i])) {
      throw std::invalid_argument("identify_fopdt: sample " + std::to_string(i) + " is not finite");
    }
    if ((i == 0 && t_s[i] < 0.0) || (i > 0 && !(t_s[i] > t_s[i - 1]))) {
      throw std::invalid_argument("identify_fopdt: time of sample " + std::to_string(i) +
                                  " must be >= 0 and increasing");
    }
  }
  const std::size_t tail = std::max<std::size_t>(1, t_s.size() / 10);
  double y_final = 0.0;
  for (std::size_t i = t_s.size() - tail; i < t_s.size(); ++i) {
    y_final += y[i] / static_cast<double>(tail);
  }
  const double change = y_final - initial_output;
  if (!(std::abs(change) > 1e-9 * (1.0 + std::abs(initial_output)))) {
    throw std::invalid_argument("identify_fopdt: the response does not leave its initial value");
  }
  // Two-point start (Smith): T = 1.5 (t63 - t28), L = t63 - T.
  const double t28 = time_of_level(t_s, y, initial_output, 0.283 * change);
  const double t63 = time_of_level(t_s, y, initial_output, 0.632 * change);
  FopdtFit fit;
  fit.model.gain = change / input_step;
  fit.model.time_constant_s = std::max(1.5 * (t63 - t28), 1e-6 * (t_s.back() - t_s.front()) + 1e-12);
  fit.model.dead_time_s = std::max(0.0, t63 - fit.model.time_constant_s);

  Eigen::Matrix3d jtj;
  Eigen::Vector3d jtr;
  double cost = sse(fit.model, t_s, y, input_step, initial_output, &jtj, &jtr);
  double lambda = 1e-3;
  for (fit.iterations = 0; fit.iterations < kMaxIterations; ++fit.iterations) {
    Eigen::Matrix3d a = jtj;
    a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
    const Eigen::Vector3d step = -a.ldlt().solve(jtr);
    FopdtModel next = fit.model;
    next.gain += step(0);
    next.time_constant_s = std::max(next.time_constant_s + step(1), 0.1 * fit.model.time_constant_s);
    next.dead_time_s = std::max(0.0, next.dead_time_s + step(2));
    Eigen::Matrix3d jtj_next;
    Eigen::Vector3d jtr_next;
    const double c = sse(next, t_s, y, input_step, initial_output, &jtj_next, &jtr_next);
    if (c < cost) {
      const bool converged = cost - c <= 1e-15 * (cost + 1e-300);
      fit.model = next;
      cost = c;
      jtj = jtj_next;
      jtr = jtr_next;
      lambda = std::max(lambda * 0.3, 1e-12);
      if (converged) {
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e12) {
        break;
      }
    }
  }
  fit.rms_error = std::sqrt(cost / static_cast<double>(t_s.size()));
  return fit;
}

}  // namespace cncfnn::core
