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
  if (inputs < 1 || inputs > kMaxInputs) {
    fail("inputs = " + std::to_string(inputs) + ": must be in [1, " + std::to_string(kMaxInputs) + "]");
  }
  if (terms < 2 || terms > 15) fail("terms = " + std::to_string(terms) + ": must be in [2, 15]");
  if (outputs < 1 || outputs > 8) fail("outputs = " + std::to_string(outputs) + ": must be in [1, 8]");
  long long s = 1;
  for (int i = 0; i < inputs; ++i) s *= terms;
  if (s > kMaxRules) {
    fail("terms^inputs = " + std::to_string(s) + " rules: must be at most " + std::to_string(kMaxRules));
  }
  for (int i = 0; i < inputs; ++i) {
    const auto k = membership[i];
    if (k != MembershipKind::kGaussian && k != MembershipKind::kFnn5) {
      fail("membership of input " + std::to_string(i) + " = " + std::to_string(static_cast<int>(k)) +
           ": must be gaussian or fnn5");
    }
  }
}

int FnnShape::fnn5_inputs() const noexcept {
  int count = 0;
  for (int i = 0; i < inputs && i < kMaxInputs; ++i) count += membership[i] == MembershipKind::kFnn5 ? 1 : 0;
  return count;
}

int FnnShape::fnn5_row(int input, int term) const noexcept {
  if (input < 0 || input >= inputs || membership[input] != MembershipKind::kFnn5) return -1;
  int before = 0;
  for (int i = 0; i < input; ++i) before += membership[i] == MembershipKind::kFnn5 ? 1 : 0;
  return before * terms + term;
}

bool operator==(const FnnShape& a, const FnnShape& b) noexcept {
  if (a.inputs != b.inputs || a.terms != b.terms || a.outputs != b.outputs || a.tnorm != b.tnorm) return false;
  for (int i = 0; i < a.inputs && i < kMaxInputs; ++i) {
    if (a.membership[i] != b.membership[i]) return false;
  }
  return true;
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

bool membership_from_string(std::string_view word, MembershipKind& kind) noexcept {
  for (auto k : {MembershipKind::kGaussian, MembershipKind::kFnn5}) {
    if (word == to_string(k)) {
      kind = k;
      return true;
    }
  }
  return false;
}

std::string membership_list(const FnnShape& shape) {
  std::string s;
  for (int i = 0; i < shape.inputs && i < kMaxInputs; ++i) {
    if (i > 0) s += ',';
    s += to_string(shape.membership[i]);
  }
  return s;
}

}  // namespace cncfnn::core
