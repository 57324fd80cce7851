#include "core/fnn_shape.hpp"

#include <stdexcept>
#include <string>

namespace cncfnn::core {

int FnnShape::rules() const noexcept {
  int s = 1;
  for (int i = 0; i < inputs; ++i) s *= terms;
  return s;
}

void FnnShape::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("FnnShape: " + what); };
  if (inputs < 1 || inputs > 4) fail("inputs = " + std::to_string(inputs) + ": must be in [1, 4]");
  if (terms < 2 || terms > 15) fail("terms = " + std::to_string(terms) + ": must be in [2, 15]");
  if (outputs < 1 || outputs > 8) fail("outputs = " + std::to_string(outputs) + ": must be in [1, 8]");
  long long s = 1;
  for (int i = 0; i < inputs; ++i) s *= terms;
  if (s > kMaxRules) {
    fail("terms^inputs = " + std::to_string(s) + " rules: must be at most " + std::to_string(kMaxRules));
  }
}

std::string_view to_string(TNorm t) noexcept {
  switch (t) {
    case TNorm::kMin: return "min";
    case TNorm::kProduct: return "product";
  }
  return "unknown";
}

std::string_view to_string(MembershipKind k) noexcept {
  switch (k) {
    case MembershipKind::kGaussian: return "gaussian";
    case MembershipKind::kFnn5: return "fnn5";
  }
  return "unknown";
}

}  // namespace cncfnn::core
