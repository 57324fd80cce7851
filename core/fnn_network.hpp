#pragma once
// The seven-layer fuzzy neural network of Zhou, Li and Jin (2002), eqs. (3)-(9):
//   A  x_i                                  inputs
//   B  u_i = clamp(wa_i x_i, -U, U)         scaling (clamp: see below)
//   C  mu_ij = exp(-(u_i - C_ij)^2 / s_ij^2) membership (an input whose
//      FnnShape::membership is MembershipKind::kFnn5: Lee-Teng's expansion e = sum_k w23_ijk g_k(u_i), normalised as eq. (22)
//      in the kNormalised form (e - e(x_lo)) / (e(x_hi) - e(x_lo)) and clamped
//      to [0, 1]; x_lo, x_hi are the term's extrema, refreshed by
//      refresh_fnn5_extrema(), see docs/lee-teng.md)
//   D  d_l = min_i mu_{i,j_i(l)}  (or product)
//   E  p_l = d_l / sum(d)                   normalisation
//   F  f_k = sum_l We_kl p_l                singleton consequents
//   G  o_k = wf_k f_k                       output gain
// Rule l enumerates term indices with input 0 most significant: for two
// inputs l = 7 j_e + j_ec, i.e. rows e, columns ec as in the paper's Table 1.
//
// Defined behaviour at the edges (tested in tests/core/fnn_network_test.cpp):
//   * u outside the universe [-U, U] is clamped to it, so the outer terms act
//     as shoulders and the output saturates instead of decaying to 0/0;
//   * a NaN input is treated as 0 (the neutral ZO term) and +-inf saturates
//     to the universe edge; both raise kForwardFlagBadInput;
//   * if every firing strength underflows (sum(d) below kMinFiringSum), the
//     rule of the nearest centres fires alone (winner takes all) and
//     kForwardFlagNoFiring is raised; its gradient is zero except for We, wf.
// So forward() never returns NaN or inf while the parameters are finite.
//
// Sizes are fixed at construction; forward() and backward() never allocate.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/fnn5_membership.hpp"
#include "core/fnn_params.hpp"
#include "core/fnn_shape.hpp"
#include "core/forward_kernel.hpp"

namespace cncfnn::core {

enum ForwardFlag : std::uint32_t {
  kForwardFlagNone = 0,
  kForwardFlagBadInput = 1u << 0,   ///< a NaN/inf input was replaced
  kForwardFlagSaturated = 1u << 1,  ///< some scaled input was clamped to the universe
  kForwardFlagNoFiring = 1u << 2,   ///< all firing strengths underflowed: winner takes all
};

/// Below this sum of firing strengths the normalisation of layer E is not trusted.
inline constexpr double kMinFiringSum = 1e-280;

class FnnNetwork {
 public:
  /// Network with all parameters zero (use fnn_defaults.hpp for the paper's model).
  explicit FnnNetwork(const FnnShape& shape);
  /// Throws std::invalid_argument if `params` does not match `shape`.
  FnnNetwork(const FnnShape& shape, const FnnParams& params);

  [[nodiscard]] const FnnShape& shape() const noexcept { return shape_; }
  [[nodiscard]] int rules() const noexcept { return rules_; }
  [[nodiscard]] const FnnParams& params() const noexcept { return params_; }
  /// Direct access for the learner. Keep sizes unchanged.
  [[nodiscard]] FnnParams& mutable_params() noexcept { return params_; }
  /// Copies values (sizes must match; checked, throws std::invalid_argument).
  /// FNN5: keeps the given anchors (FnnParams::fnn5_anchor) where they are
  /// finite, so a saved or checkpointed network comes back bit for bit, and
  /// locates the rows that are NaN (locate_unset_fnn5_anchors()).
  void set_params(const FnnParams& params);

  // FNN5 terms (inputs of MembershipKind::kFnn5; the others are untouched).
  // Term index = its w23 row, FnnShape::fnn5_row(i, j). Each term keeps the
  // arg-min / arg-max of its expansion over its interval [C - 2 sigma,
  // C + 2 sigma] (relative to C and sigma) in params().fnn5_anchor, so that
  // its value is exactly min-max normalised (eq. 22) right after a refresh and
  // a smooth function of the parameters in between. A refresh costs ~1e3 exp()
  // per term and allocates nothing; the learner refreshes one term per update.
  [[nodiscard]] int fnn5_term_count() const noexcept { return static_cast<int>(fnn5_.size()); }
  /// Re-locates the anchors of `term` (all terms) and writes them into params().
  void refresh_fnn5_extrema(int term) noexcept;
  void refresh_fnn5_extrema() noexcept;
  /// Re-locates only the terms whose anchors are NaN (not located).
  void locate_unset_fnn5_anchors() noexcept;
  /// Term (i, j) with the current parameters and extrema (tests, tools).
  /// Input i must be an FNN5 input; a default (all-zero) term otherwise.
  [[nodiscard]] Fnn5Membership fnn5_membership(int i, int j) const noexcept;

  /// Layers A-G for input `x` (n entries). Caches every layer for backward().
  const Eigen::VectorXd& forward(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;

  /// Gradient of a cost J with respect to every parameter, given dJ/do (m
  /// entries) at the last forward() input. Uses the full layer-E derivative
  /// dJ/dd_l = sum_k dJ/df_k (We_kl - f_k) / sum(d) (NOTES.md item 2) and, for
  /// the min t-norm, routes dJ/dd_l to the arg-min membership of rule l; on a
  /// tie the lowest input index wins (NOTES.md item 3).
  void backward(const Eigen::Ref<const Eigen::VectorXd>& dj_do, FnnParams& grad) noexcept;

  // Cached layers of the last forward() call.
  [[nodiscard]] const Eigen::VectorXd& output() const noexcept { return out_; }
  [[nodiscard]] const Eigen::VectorXd& scaled_input() const noexcept { return u_; }
  [[nodiscard]] const Eigen::MatrixXd& membership() const noexcept { return mu_; }
  [[nodiscard]] const Eigen::VectorXd& firing() const noexcept { return d_; }
  /// Layer E. The AVX2 kernel's output needs only sum(d), so with it p is
  /// computed here on first use after forward() (same values either way).
  [[nodiscard]] const Eigen::VectorXd& normalized_firing() const noexcept {
    if (p_pending_) materialize_normalized_firing();
    return p_;
  }
  [[nodiscard]] const Eigen::VectorXd& pre_gain_output() const noexcept { return f_; }
  [[nodiscard]] double firing_sum() const noexcept { return firing_sum_; }
  [[nodiscard]] std::uint32_t forward_flags() const noexcept { return flags_; }

  /// The implementation of layers C-F in use; best_forward_kernel() at construction.
  [[nodiscard]] ForwardKernel kernel() const noexcept { return kernel_; }
  /// Chooses another implementation (tests, benchmarks). Throws
  /// std::invalid_argument if `kernel` is not supported for this shape and CPU.
  void set_kernel(ForwardKernel kernel);

  /// Term index of input `input` in rule `rule` (input 0 most significant).
  [[nodiscard]] int term_of_rule(int rule, int input) const noexcept;

 private:
  void fire_rules() noexcept;
  void consequents() noexcept;  // layer F from p_
  void route_min_2x7(double mean_dp) noexcept;  // backward through layer D, fixed kernels
  void materialize_normalized_firing() const noexcept;  // p_ = d_ / sum(d)
  template <int kTerms>
  void memberships_and_rules_fixed() noexcept;
  void fire_nearest_rule() noexcept;
  // FNN5 terms: copy centre, sigma, w23 and the anchors of the term of w23 row `row` into its evaluator.
  Fnn5Membership& fnn5_term(int row) noexcept;
  // Copy the parameters of w23 row `row` (term j of input i) into `term`.
  void load_fnn5_term(Fnn5Membership& term, int row, int i, int j) const noexcept;

  FnnShape shape_;
  int rules_;
  ForwardKernel kernel_;
  FnnParams params_;
  std::array<int, kMaxInputs> stride_{};  // rule-index stride of each input

  // Cached layers and work space, sized at construction.
  Eigen::VectorXd x_used_;       // inputs after NaN/inf replacement
  Eigen::VectorXd u_;            // layer B
  std::array<bool, kMaxInputs> clamped_{};
  Eigen::MatrixXd mu_;           // layer C, n x T
  Eigen::VectorXd d_;            // layer D
  mutable Eigen::VectorXd p_;    // layer E (lazy after the AVX2 kernel: p_pending_)
  mutable bool p_pending_ = false;
  Eigen::VectorXd f_;            // layer F
  Eigen::VectorXd out_;          // layer G
  double firing_sum_ = 0.0;
  std::uint32_t flags_ = kForwardFlagNone;
  bool winner_takes_all_ = false;

  Eigen::VectorXd gf_;           // dJ/df
  Eigen::VectorXd dp_;           // dJ/dp
  Eigen::MatrixXd dmu_;          // dJ/dmu
  std::vector<Fnn5Membership> fnn5_;  // one evaluator per w23 row, synced from params_ on use
  std::vector<unsigned char> fnn5_clamped_;  // forward() clamped the term of w23 row r to [0, 1]
  std::array<int, kMaxInputs> fnn5_input_{};  // input of the k-th FNN5 input (row / T -> input)
};

}  // namespace cncfnn::core
