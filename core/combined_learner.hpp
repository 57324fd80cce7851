#pragma once
// Combined learning (CL) of Zhou et al., Section 3, with the slips of the paper
// fixed (NOTES.md items 2-6):
//   EBP phase: gradient descent on wa, C, sigma, wf (and, for FNN5 terms, the
//     component weights w23, after each such update one term's extrema are
//     re-located, round robin) with the analytic gradients
//     of FnnNetwork::backward(). Rates fixed or the one-step optimum; in both
//     modes the joint bound B = sum_p eta_p s_p is capped at max_step_fraction
//     (< 2) on every update, where s_p = sum_k (de_k/dw_p)^2 for the quadratic
//     cost and s_p = (dE/dw_p)^2 for the quartic cost.
//   SN phase: recursive least squares on each output's consequents We_k with
//     regressor wf_k p (the wf^2 weighting of eq. 35) and forgetting.
//   Phases on the filtered cost E_f with hysteresis: EBP -> SN at eps_ebp,
//     SN -> converged at eps_sn, back to SN above resume_sn_factor * eps_sn,
//     back to EBP above back_to_ebp_factor * eps_ebp.
//   Guards after every update, relative to the reference parameters (those the
//     network had when the learner was built): widths >= min_sigma and within
//     their ratio band, centres within centre_trust_region and ordered at least
//     min_centre_gap apart inside the universe, gains within their ratio band,
//     We within consequent_trust_region and |We| <= consequent_limit; a
//     non-finite candidate is rejected and the previous parameters kept.
// No allocation after construction.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/combined_learning_config.hpp"
#include "core/feed_controller.hpp"
#include "core/fnn_network.hpp"
#include "core/recursive_least_squares.hpp"

namespace cncfnn::core {

struct LearnResult {
  LearningPhase phase = LearningPhase::kEbp;  ///< phase that handled this step
  double cost = 0.0;           ///< E = sum e^2 / 2 of this step
  double cost_filtered = 0.0;  ///< E_f used for phase decisions
  double bound = 0.0;          ///< B = sum_p eta_p s_p of the EBP update (0 otherwise)
  std::uint32_t flags = kControllerFlagNone;
  bool updated = false;        ///< parameters changed
};

/// Learner state that a saved model carries (the network's parameters aside).
struct LearnerState {
  LearningPhase phase = LearningPhase::kEbp;
  double cost_filtered = 0.0;
  std::uint64_t updates = 0;
  /// FNN5: the term whose eq. (22) anchors the next EBP update re-locates
  /// (round robin over FnnNetwork::refresh_fnn5_extrema(term)); kept so that a
  /// reloaded controller goes on learning exactly as the running one would.
  int fnn5_next_term = 0;
};

class CombinedLearner {
 public:
  /// Sized for `network`. Its current parameters become the reference of the
  /// guards' trust regions. Throws std::invalid_argument if the config is invalid.
  CombinedLearner(const FnnNetwork& network, const CombinedLearningConfig& config);

  /// One learning step. Precondition: network.forward(x) was the last call on
  /// `network`; `output_error` (m) is y - o for that forward pass.
  LearnResult learn(FnnNetwork& network, const Eigen::Ref<const Eigen::VectorXd>& output_error) noexcept;

  /// Force a phase (tests, tools); EBP resets nothing, SN keeps Q.
  void set_phase(LearningPhase phase) noexcept { state_.phase = phase; }
  /// Back to EBP with Q = Q_0 and E_f = 0.
  void reset() noexcept;

  [[nodiscard]] const CombinedLearningConfig& config() const noexcept { return config_; }
  [[nodiscard]] const LearnerState& state() const noexcept { return state_; }
  void set_state(const LearnerState& s) noexcept { state_ = s; }
  [[nodiscard]] const RecursiveLeastSquares& rls(int output) const noexcept {
    return rls_[static_cast<std::size_t>(output)];
  }
  [[nodiscard]] RecursiveLeastSquares& mutable_rls(int output) noexcept {
    return rls_[static_cast<std::size_t>(output)];
  }

  /// Exposed for tests: the EBP and SN updates on their own, without phase logic.
  LearnResult ebp_step(FnnNetwork& network, const Eigen::Ref<const Eigen::VectorXd>& output_error) noexcept;
  LearnResult sn_step(FnnNetwork& network, const Eigen::Ref<const Eigen::VectorXd>& output_error) noexcept;

 private:
  void update_phase(double cost_filtered) noexcept;
  /// Returns kControllerFlagParamClamped if a guard acted.
  std::uint32_t apply_guards(FnnParams& p) const noexcept;

  CombinedLearningConfig config_;
  LearnerState state_;
  FnnParams reference_;  // parameters at construction: centre of the trust regions
  std::vector<RecursiveLeastSquares> rls_;

  // Work space.
  std::vector<FnnParams> jac_;  // d o_k / d params, one per output
  FnnParams grad_;              // d J / d params
  FnnParams sens_;              // s_p
  FnnParams candidate_;
  Eigen::VectorXd seed_;
  Eigen::VectorXd phi_;
  Eigen::VectorXd delta_;
};

}  // namespace cncfnn::core
