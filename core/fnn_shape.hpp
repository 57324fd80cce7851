#pragma once
// Sizes and structural choices of a Zhou-Li-Jin fuzzy neural network. Fixed
// when a network is constructed; nothing allocates after that.

#include <array>
#include <cstdint>
#include <string>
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

/// Most inputs a network may have.
inline constexpr int kMaxInputs = 4;

/// The layer C family of each input (all terms of one input share it), as in
/// LeeTengNetwork. Converts implicitly from one MembershipKind, meaning "every
/// input alike", so `shape.membership = MembershipKind::kFnn5` keeps its
/// meaning; per_input() or set() make a mixed network.
class InputMemberships {
 public:
  constexpr InputMemberships() noexcept = default;  ///< every input Gaussian
  // NOLINTNEXTLINE(google-explicit-constructor): the all-inputs convenience
  constexpr InputMemberships(MembershipKind all) noexcept { kinds_.fill(all); }
  /// Kinds of inputs 0, 1, ... in order, e.g. per_input({kGaussian, kFnn5});
  /// inputs past the list are Gaussian.
  template <std::size_t N>
    requires(N >= 1 && N <= static_cast<std::size_t>(kMaxInputs))
  static constexpr InputMemberships per_input(const MembershipKind (&kinds)[N]) noexcept {
    InputMemberships m;
    for (std::size_t i = 0; i < N; ++i) m.kinds_[i] = kinds[i];
    return m;
  }

  /// Kind of input `input` (0 <= input < kMaxInputs).
  [[nodiscard]] constexpr MembershipKind operator[](int input) const noexcept {
    return kinds_[static_cast<std::size_t>(input)];
  }
  constexpr void set(int input, MembershipKind kind) noexcept { kinds_[static_cast<std::size_t>(input)] = kind; }

  // No operator==: slots past a shape's inputs carry no meaning, so a
  // comparison needs the input count (FnnShape's operator== has it).

 private:
  std::array<MembershipKind, kMaxInputs> kinds_{};
};

struct FnnShape {
  int inputs = 2;   ///< n (default: e and ec)
  int terms = 7;    ///< linguistic terms per input (NB..PB)
  int outputs = 1;  ///< m
  TNorm tnorm = TNorm::kMin;
  InputMemberships membership;  ///< layer C family per input (default: all Gaussian)

  /// S = terms^inputs.
  [[nodiscard]] int rules() const noexcept;
  /// Throws std::invalid_argument naming the field and the allowed range.
  void validate() const;

  /// Layer C family of input `input` (0 <= input < inputs).
  [[nodiscard]] MembershipKind membership_of(int input) const noexcept { return membership[input]; }
  /// Some input has FNN5 terms.
  [[nodiscard]] bool any_fnn5() const noexcept { return fnn5_inputs() > 0; }
  /// Every input has FNN5 terms.
  [[nodiscard]] bool all_fnn5() const noexcept { return fnn5_inputs() == inputs; }
  /// Number of inputs with FNN5 terms.
  [[nodiscard]] int fnn5_inputs() const noexcept;
  /// Row of FnnParams::w23 for term `term` of input `input`: the FNN5 inputs'
  /// terms in input order, r = (FNN5 inputs before `input`) * terms + term;
  /// -1 if `input` is Gaussian.
  [[nodiscard]] int fnn5_row(int input, int term) const noexcept;

  /// Equal sizes, t-norm, and membership kinds of inputs 0 .. inputs-1.
  friend bool operator==(const FnnShape& a, const FnnShape& b) noexcept;
};

/// Most rules a network may have (7^4); keeps the RLS covariance in memory bounds.
inline constexpr int kMaxRules = 2401;

[[nodiscard]] std::string_view to_string(TNorm t) noexcept;
[[nodiscard]] std::string_view to_string(MembershipKind k) noexcept;
/// "gaussian" or "fnn5" to the kind; false for any other word.
[[nodiscard]] bool membership_from_string(std::string_view word, MembershipKind& kind) noexcept;
/// The kinds of the shape's inputs, comma separated: "gaussian,fnn5".
[[nodiscard]] std::string membership_list(const FnnShape& shape);

}  // namespace cncfnn::core
