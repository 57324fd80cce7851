#pragma once
// Sizes and structural choices of a Zhou-Li-Jin fuzzy neural network. Fixed
// when a network is constructed; nothing allocates after that.

#include <cstdint>
#include <string_view>

namespace cncfnn::core {

/// Layer D conjunction.
enum class TNorm : std::uint8_t {
  kMin = 0,      ///< the paper's minimum operator (sub-gradient to the arg-min term)
  kProduct = 1,  ///< algebraic product (smooth)
};

/// Layer C membership-function family.
enum class MembershipKind : std::uint8_t {
  kGaussian = 0,  ///< exp(-(u - C)^2 / sigma^2), the paper's bell
  kFnn5 = 1,      ///< Lee-Teng sum of small Gaussians (core/fnn5_membership.hpp)
};

/// Half-width of the universe of discourse: every input and the consequents
/// live on [-kUniverse, kUniverse] (the paper's [-6, 6]).
inline constexpr double kUniverse = 6.0;

struct FnnShape {
  int inputs = 2;   ///< n (default: e and ec)
  int terms = 7;    ///< linguistic terms per input (NB..PB)
  int outputs = 1;  ///< m
  TNorm tnorm = TNorm::kMin;
  MembershipKind membership = MembershipKind::kGaussian;

  /// S = terms^inputs.
  [[nodiscard]] int rules() const noexcept;
  /// Throws std::invalid_argument naming the field and the allowed range.
  void validate() const;
  friend bool operator==(const FnnShape&, const FnnShape&) = default;
};

/// Most rules a network may have (7^4); keeps the RLS covariance in memory bounds.
inline constexpr int kMaxRules = 2401;

[[nodiscard]] std::string_view to_string(TNorm t) noexcept;
[[nodiscard]] std::string_view to_string(MembershipKind k) noexcept;

}  // namespace cncfnn::core
