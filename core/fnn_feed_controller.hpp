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
// Gain scheduling (gain_scheduling, off by default): the output is multiplied
// by g0 / g_hat outside the network, g_hat from the online identifier
// (core/process_gain_estimator.hpp, fed with the applied override, the force,
// dt and "in a cut") or from the operating point (secant); the scale moves only
// on a valid estimate, rate-limited, and is held otherwise. The learner's joint
// bound is computed on the network's output, so it holds whatever the scale
// (docs/zhou-fnn.md, "Scheduled output scaling and the joint bound").
// Error wall (error_wall_pct, error_wall_gain): e beyond a band around the
// reference reaches the network (1 + gain) times amplified, so the rules
// react to a step-up harder than the PI-like surface near ZO
// (core/fnn_error_wall.hpp; the learner's teacher keeps the true error).
// With learning off the same class is the fixed Table-1 "fuzzy" controller.
//
// The output gain wf is per controller step. The step period is this
// controller's own configured period (period_s), stated next to the gain, not
// the daemon's thread period.

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "core/combined_learner.hpp"
#include "core/combined_learning_config.hpp"
#include "core/feed_controller.hpp"
#include "core/fnn_error_wall.hpp"
#include "core/fnn_model.hpp"
#include "core/fnn_network.hpp"
#include "core/process_gain_estimator.hpp"

namespace cncfnn::core {

/// The learning settings used in the feed loop by default: the paper's
/// thresholds, gains not learned online, a gentle normalised step.
[[nodiscard]] CombinedLearningConfig default_feed_learning_config();

/// The process identifier's settings in the feed loop: the estimator's
/// defaults with the prior at the reference gain (the scale starts at 1).
[[nodiscard]] ProcessGainEstimatorConfig default_feed_identifier_config();

/// Process gain (N per % override) of the processes the default scaling was
/// tuned on: the identifier's estimate on the paper's plant (docs/adaptation.md).
inline constexpr double kReferenceProcessGainNPerPct = 2.5;

/// Where gain scheduling takes the process gain g_hat from.
enum class GainSource : std::uint8_t {
  /// The online identifier (core::ProcessGainEstimator), only while valid().
  kIdentifier = 0,
  /// The operating point: with F ~ u^x (Kienzle: x = 1 - m_c), dF/du =
  /// x F / u, taken at the reference and the low-passed applied override.
  kSecant = 1,
};

struct FnnFeedControllerConfig {
  bool learning = true;                     ///< false: the fixed Table-1 fuzzy controller
  TNorm tnorm = TNorm::kMin;
  /// Plain Gaussian or Lee-Teng FNN5 terms, per input (0: e, 1: ec); a single
  /// MembershipKind assigned here means both inputs.
  InputMemberships membership = MembershipKind::kGaussian;
  double period_s = 0.008;                  ///< controller step period the gains are meant for
  /// |e| at the universe edge: wa_e = 6 / range. With the ec range below this
  /// gives the Table-1 surface (slope 1 label per label near ZO) the small-signal
  /// gains of the shipped PI: Kp = wf (6 / ec range) / period = 0.3 %/N,
  /// Ki = wf (6 / e range) / period = 2.5 %/(N s) (docs/adaptation.md,
  /// "Why fnn and fuzzy hunted": 200 N / 1500 N/s were 5x the PI's).
  double error_range_n = 900.0;
  double error_rate_range_n_per_s = 7500.0;  ///< |ec| at the universe edge (error_range / this ~ loop delay)
  /// ec is the rate of the force through a first-order low-pass of this time
  /// constant (0: the raw difference; filtering alone made the hunting worse,
  /// docs/adaptation.md, "Why fnn and fuzzy hunted").
  double error_rate_filter_s = 0.0;
  double output_gain_pct = 3.0;             ///< wf: override change per universe unit per step
  /// The error wall (core/fnn_error_wall.hpp): beyond error_wall_pct of the
  /// reference the e input is amplified by 1 + error_wall_gain, so the rules
  /// react to a step-up more strongly than the PI-like surface near ZO
  /// (docs/adaptation.md, "The error wall"). error_wall_gain 0: off.
  double error_wall_pct = 3.0;
  double error_wall_gain = 4.0;
  double feedback_error_gain_pct_per_n = 0.015;  ///< K_e
  double reference_time_constant_s = 0.05;  ///< T_ref of the reference response
  int learning_delay_steps = 4;             ///< credit delay (about the dead time), 0..kMaxLearningDelay
  double override_max_pct = 254.0;          ///< request ceiling (the supervisor clamps again)
  double windup_tolerance_pct = 1.5;        ///< own command kept while |command - applied| <= this
  CombinedLearningConfig learning_config = default_feed_learning_config();
  /// Gain scheduling: the output is scaled by g0 / g_hat (g_hat from the
  /// online identifier, only while it is valid, rate-limited, held otherwise),
  /// so the loop gain wf * g stays the tuned one on every process.
  bool gain_scheduling = false;
  double reference_gain_n_per_pct = kReferenceProcessGainNPerPct;  ///< g0
  double gain_scale_min = 0.25;       ///< bounds of g0 / g_hat
  double gain_scale_max = 4.0;
  double gain_scale_rate_per_s = 2.0;  ///< |d ln(scale) / dt| at most
  GainSource gain_source = GainSource::kIdentifier;
  double secant_exponent = 0.7;       ///< x of F ~ u^x (kSecant)
  double secant_time_constant_s = 0.2;  ///< low-pass of the applied override (kSecant)
  ProcessGainEstimatorConfig identifier = default_feed_identifier_config();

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

  /// A tool change on the real-time path: another model of this controller's
  /// shape (checked before, e.g. by load_warm_start; anchors located) becomes
  /// the live one and its checkpoint. Equal sizes are copied without
  /// allocating; any size that differs returns false and changes nothing.
  /// The loop state stays (the command the next step builds on), so the
  /// override does not step; the learning history restarts, as it does
  /// after restore_checkpoint(), because it was credited to the old rules.
  bool adopt_model(const FnnParams& params, const Eigen::MatrixXd& we_initial, const LearnerState& learner,
                   const Eigen::MatrixXd& covariance) noexcept;
  /// The consequents before any learning, of the live model.
  [[nodiscard]] const Eigen::MatrixXd& we_initial() const noexcept { return we_initial_; }

  /// Remember the current parameters as the last good model (no allocation).
  void checkpoint() noexcept;
  /// Back to the last checkpoint, learner restarted in EBP (no allocation).
  /// The network is the checkpointed one bit for bit (FNN5 anchors included).
  void restore_checkpoint() noexcept;

  [[nodiscard]] const FnnNetwork& network() const noexcept { return network_; }
  [[nodiscard]] const CombinedLearner& learner() const noexcept { return learner_; }
  [[nodiscard]] const FnnFeedControllerConfig& config() const noexcept { return config_; }
  /// The online process identifier (updated only with gain_scheduling on).
  [[nodiscard]] const ProcessGainEstimator& identifier() const noexcept { return identifier_; }
  /// Current output scaling g0 / g_hat (1 without gain scheduling).
  [[nodiscard]] double gain_scale() const noexcept { return gain_scale_; }
  /// The process gain estimate the scale follows (0 before the first valid one).
  [[nodiscard]] double scheduled_gain_n_per_pct() const noexcept { return gain_n_per_pct_; }
  /// B of the last learning update (0 if the last step did not learn).
  [[nodiscard]] double last_learning_bound() const noexcept { return last_bound_; }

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
  double filtered_force_n_ = 0.0;
  ProcessGainEstimator identifier_;
  double gain_scale_ = 1.0;
  double gain_n_per_pct_ = 0.0;  // g_hat the scale was last driven by (0: none yet)
  double secant_override_pct_ = 0.0;
  bool have_secant_override_ = false;
  double last_bound_ = 0.0;

  void schedule_gain(const FeedControlInput& in) noexcept;
  [[nodiscard]] double estimate_gain(const FeedControlInput& in) noexcept;
};

}  // namespace cncfnn::core
