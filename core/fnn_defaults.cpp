#include "core/fnn_defaults.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cncfnn::core {

double term_value(int index, int terms) noexcept {
  return -kUniverse + 2.0 * kUniverse * index / (terms - 1);
}

double default_sigma(int terms) noexcept {
  const double spacing = 2.0 * kUniverse / (terms - 1);
  // exp(-(spacing/2)^2 / sigma^2) = 1/2
  return spacing / (2.0 * std::sqrt(std::log(2.0)));
}

int nearest_term(double value, int terms) noexcept {
  if (!std::isfinite(value)) return value > 0 ? terms - 1 : 0;
  const double spacing = 2.0 * kUniverse / (terms - 1);
  const long idx = std::lround((value + kUniverse) / spacing);
  return static_cast<int>(std::clamp<long>(idx, 0, terms - 1));
}

std::string_view term_label(int index, int terms) noexcept {
  static constexpr std::array<std::string_view, 15> kGeneric = {
      "T0", "T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T9", "T10", "T11", "T12", "T13", "T14"};
  if (terms == 7 && index >= 0 && index < 7) return kSevenLabels[static_cast<std::size_t>(index)];
  if (index >= 0 && index < 15) return kGeneric[static_cast<std::size_t>(index)];
  return "?";
}

FnnParams default_params(const FnnShape& shape, std::span<const double> input_gains,
                         std::span<const double> output_gains) {
  shape.validate();
  if (static_cast<int>(input_gains.size()) != shape.inputs) {
    throw std::invalid_argument("default_params: " + std::to_string(input_gains.size()) +
                                " input gains for " + std::to_string(shape.inputs) + " inputs");
  }
  if (static_cast<int>(output_gains.size()) != shape.outputs) {
    throw std::invalid_argument("default_params: " + std::to_string(output_gains.size()) +
                                " output gains for " + std::to_string(shape.outputs) + " outputs");
  }
  FnnParams p(shape);
  const int t = shape.terms;
  for (int i = 0; i < shape.inputs; ++i) {
    p.wa(i) = input_gains[static_cast<std::size_t>(i)];
    for (int j = 0; j < t; ++j) {
      p.centre(i, j) = term_value(j, t);
      p.sigma(i, j) = default_sigma(t);
    }
  }
  const bool table1 = shape.inputs == 2 && t == 7;
  for (int l = 0; l < shape.rules(); ++l) {
    double value = 0.0;
    if (table1) {
      value = term_value(kZhouTable1[static_cast<std::size_t>(l / 7)][static_cast<std::size_t>(l % 7)], 7);
    } else {
      double sum = 0.0;
      int rest = l;
      for (int i = shape.inputs - 1; i >= 0; --i) {
        sum += term_value(rest % t, t);
        rest /= t;
      }
      value = term_value(nearest_term(std::clamp(-sum, -kUniverse, kUniverse), t), t);
    }
    for (int k = 0; k < shape.outputs; ++k) p.we(k, l) = value;
  }
  for (int k = 0; k < shape.outputs; ++k) p.wf(k) = output_gains[static_cast<std::size_t>(k)];
  return p;
}

}  // namespace cncfnn::core
