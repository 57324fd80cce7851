#pragma once
// Feed-rate control with the Zhou FNN (Section 5 of the paper):
//   inputs   e  = F_m - F_r              (N; sign convention of fnn_defaults.hpp)
//            ec = (F_m,k - F_m,k-1) / dt (N/s; a rate, so wa does not hide dt)
//   output   o  = override change this step (%), integrated into the
//            command: V_com = V_k + dV_k (eq. 57). V_k is the controller's own
//            last command while the CNC follows it within windup_tolerance_pct,
//            and the override the CNC actually applied otherwise (the
//            supervisor clamped it, the CNC is on feed hold): bumpless and
//            without wind-up, yet steps below the CNC's 1 % resolution are not
//            rounded away each step.
//   learning feedback-error learning: the output should have been lower by
//            K_e r, so the learner's output error is -K_e r and E = (K_e r)^2/2
//            (NOTES.md item 7: eps_ebp = 0.01 is about 9.4 N of error).
//            Two deviations from the paper make this stable in a loop with dead
//            time (docs/zhou-fnn.md explains them and tests/core shows the
//            failure without them):
//            * r = e + T_ref ec is the error against a first-order reference
//              response, not e alone: a force already returning to the
//              reference at the wanted rate is not "corrected" again, which
//              otherwise winds the rule table up into a limit cycle;
//            * the correction is credited to the input of learning_delay_steps
//              ago, the step whose action the force now shows (credit
//              assignment as in Procyk-Mamdani's self-organising controller),
//              and only if the CNC carried that step's command out (not
//              clamped, slew-limited or held by the supervisor).
//            The gains wa, wf are not learned online by default (weights 0):
//            in this loop their gradient only ever asks for more loop gain.
//            The other parameters stay in trust regions around Table 1
//            (default_feed_learning_config()); without them the rule table
//            winds up over minutes of cutting (shown in the tests).
// With learning off the same class is the fixed Table-1 "fuzzy" controller.
//
// The output gain wf is per controller step. The step period is this
// controller's own configured period (period_s), stated next to the gain, not
// the daemon's thread period.

#include <array>
#include <string_view>

#include <Eigen/Core>

#include "core/combined_learner.hpp"
#include "core/combined_learning_config.hpp"
#include "core/feed_controller.hpp"
#include "core/fnn_model.hpp"
#include "core/fnn_network.hpp"

namespace cncfnn::core {

/// The learning settings used in the feed loop by default: the paper's
/// thresholds, gains not learned online, a gentle normalised step.
[[nodiscard]] CombinedLearningConfig default_feed_learning_config();

struct FnnFeedControllerConfig {
  bool learning = true;                     ///< false: the fixed Table-1 fuzzy controller
  TNorm tnorm = TNorm::kMin;
  /// Plain Gaussian or Lee-Teng FNN5 terms, per input (0: e, 1: ec); a single
  /// MembershipKind assigned here means both inputs.
  InputMemberships membership = MembershipKind::kGaussian;
  double period_s = 0.008;                  ///< controller step period the gains are meant for
  double error_range_n = 200.0;             ///< |e| at the universe edge: wa_e = 6 / range
  double error_rate_range_n_per_s = 1500.0;  ///< |ec| at the universe edge (error_range / this ~ loop delay)
  double output_gain_pct = 3.0;             ///< wf: override change per universe unit per step
  double feedback_error_gain_pct_per_n = 0.015;  ///< K_e
  double reference_time_constant_s = 0.05;  ///< T_ref of the reference response
  int learning_delay_steps = 4;             ///< credit delay (about the dead time), 0..kMaxLearningDelay
  double override_max_pct = 254.0;          ///< request ceiling (the supervisor clamps again)
  double windup_tolerance_pct = 1.5;        ///< own command kept while |command - applied| <= this
  CombinedLearningConfig learning_config = default_feed_learning_config();

  /// Every problem as "field = value: must be ..."; empty when valid.
  [[nodiscard]] std::vector<std::string> problems() const;
  /// The default model these gains describe (2 inputs, 7 terms, 1 output).
  [[nodiscard]] FnnModel default_model() const;
};

inline constexpr int kMaxLearningDelay = 32;

class FnnFeedController final : public FeedController {
 public:
  /// Throws std::invalid_argument listing every config problem.
  explicit FnnFeedController(const FnnFeedControllerConfig& config);

  [[nodiscard]] std::string_view name() const noexcept override;
  void reset(double override_pct) noexcept override;
  [[nodiscard]] FeedControlOutput step(const FeedControlInput& in) noexcept override;

  /// Warm start. Throws std::invalid_argument if the model does not fit
  /// (2 inputs, 1 output, same rule count); the controller is unchanged then.
  /// FNN5: keeps the model's eq. (22) anchors and refresh position, so a
  /// model() of a running controller loads as that controller bit for bit
  /// (a model without anchors has them located here).
  void load_model(const FnnModel& model);
  /// Snapshot of the current model (allocates: not for the real-time path).
  [[nodiscard]] FnnModel model() const;

  /// Remember the current parameters as the last good model (no allocation).
  void checkpoint() noexcept;
  /// Back to the last checkpoint, learner restarted in EBP (no allocation).
  /// The network is the checkpointed one bit for bit (FNN5 anchors included).
  void restore_checkpoint() noexcept;

  [[nodiscard]] const FnnNetwork& network() const noexcept { return network_; }
  [[nodiscard]] const CombinedLearner& learner() const noexcept { return learner_; }
  [[nodiscard]] const FnnFeedControllerConfig& config() const noexcept { return config_; }

 private:
  FnnFeedControllerConfig config_;
  FnnNetwork network_;
  CombinedLearner learner_;
  Eigen::MatrixXd we_initial_;
  FnnParams good_params_;
  Eigen::Vector2d x_{0.0, 0.0};
  std::array<Eigen::Vector2d, kMaxLearningDelay + 1> history_{};  // past inputs, ring buffer
  std::array<bool, kMaxLearningDelay + 1> carried_out_{};        // was that step's command applied?
  int history_head_ = 0;
  int history_count_ = 0;
  Eigen::Matrix<double, 1, 1> out_err_{0.0};
  double last_force_n_ = 0.0;
  bool have_last_force_ = false;
  double command_pct_ = 100.0;
  bool have_command_ = false;
};

}  // namespace cncfnn::core
