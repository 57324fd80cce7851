#include "core/fnn_feed_controller.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cncfnn::core {

namespace {

void positive(std::vector<std::string>& out, const char* name, double v, double hi) {
  if (!(v > 0.0) || !(v <= hi)) {
    std::ostringstream s;
    s << name << " = " << v << ": must be in (0, " << hi << "]";
    out.push_back(s.str());
  }
}

FnnShape controller_shape(const FnnFeedControllerConfig& c) {
  FnnShape s;
  s.inputs = 2;
  s.terms = 7;
  s.outputs = 1;
  s.tnorm = c.tnorm;
  s.membership = c.membership;
  return s;
}

FnnFeedControllerConfig validated(const FnnFeedControllerConfig& c) {
  const auto p = c.problems();
  if (!p.empty()) {
    std::string msg = "fnn controller config:";
    for (const auto& s : p) msg += "\n  " + s;
    throw std::invalid_argument(msg);
  }
  return c;
}

}  // namespace

CombinedLearningConfig default_feed_learning_config() {
  CombinedLearningConfig c;
  c.weight_wa = 0.0;
  c.weight_wf = 0.0;
  c.step_fraction = 0.01;
  // Trust regions around Table 1: the learned controller stays a bounded
  // perturbation of the fixed one, whose loop is stable. One label (2 units)
  // for a consequent is the size of change the paper's Table 3 shows.
  c.consequent_trust_region = 2.0;
  // Centres within 0.2 and widths within [0.9, 1.1] (were 0.5 and [0.7, 1.5]):
  // moved terms change the slope near ZO, the small-signal gain; with the
  // error wall the wider regions let the learned loop limit-cycle on the
  // stiffest suite process (docs/adaptation.md, "Tighter antecedent trust").
  c.centre_trust_region = 0.2;
  c.width_ratio_min = 0.9;
  c.width_ratio_max = 1.1;
  // SN: a memory of 2000 steps (16 s). With lambda = 0.995 (1.6 s) the
  // consequents followed every few seconds of error: one more fast integrator
  // in the loop, a slow override wander of 2-3 % on the wear processes
  // (docs/adaptation.md, "Adaptation (measured)").
  c.forgetting = 0.9995;
  return c;
}

ProcessGainEstimatorConfig default_feed_identifier_config() {
  ProcessGainEstimatorConfig c;
  c.prior_gain_n_per_pct = kReferenceProcessGainNPerPct;
  return c;
}

std::vector<std::string> FnnFeedControllerConfig::problems() const {
  std::vector<std::string> p;
  positive(p, "period_s", period_s, 10.0);
  positive(p, "error_range_n", error_range_n, 1e6);
  positive(p, "error_rate_range_n_per_s", error_rate_range_n_per_s, 1e9);
  positive(p, "output_gain_pct", output_gain_pct, 100.0);
  positive(p, "feedback_error_gain_pct_per_n", feedback_error_gain_pct_per_n, 100.0);
  positive(p, "override_max_pct", override_max_pct, 254.0);
  positive(p, "windup_tolerance_pct", windup_tolerance_pct, 50.0);
  if (!(reference_time_constant_s >= 0.0) || !(reference_time_constant_s <= 10.0)) {
    std::ostringstream s;
    s << "reference_time_constant_s = " << reference_time_constant_s << ": must be in [0, 10]";
    p.push_back(s.str());
  }
  if (learning_delay_steps < 0 || learning_delay_steps > kMaxLearningDelay) {
    p.push_back("learning_delay_steps = " + std::to_string(learning_delay_steps) + ": must be in [0, " +
                std::to_string(kMaxLearningDelay) + "]");
  }
  if (!(error_rate_filter_s >= 0.0) || !(error_rate_filter_s <= 10.0)) {
    std::ostringstream s;
    s << "error_rate_filter_s = " << error_rate_filter_s << ": must be in [0, 10]";
    p.push_back(s.str());
  }
  if (!(error_wall_pct >= 0.0) || !(error_wall_pct <= 100.0)) {
    std::ostringstream s;
    s << "error_wall_pct = " << error_wall_pct << ": must be in [0, 100]";
    p.push_back(s.str());
  }
  if (!(error_wall_gain >= 0.0) || !(error_wall_gain <= 1000.0)) {
    std::ostringstream s;
    s << "error_wall_gain = " << error_wall_gain << ": must be in [0, 1000]";
    p.push_back(s.str());
  }
  positive(p, "reference_gain_n_per_pct", reference_gain_n_per_pct, 1e4);
  positive(p, "gain_scale_min", gain_scale_min, 1.0);
  if (!(gain_scale_max >= 1.0) || !(gain_scale_max <= 100.0)) {
    std::ostringstream s;
    s << "gain_scale_max = " << gain_scale_max << ": must be in [1, 100]";
    p.push_back(s.str());
  }
  positive(p, "gain_scale_rate_per_s", gain_scale_rate_per_s, 1e3);
  positive(p, "secant_exponent", secant_exponent, 10.0);
  positive(p, "secant_time_constant_s", secant_time_constant_s, 100.0);
  try {
    identifier.validate();
  } catch (const std::invalid_argument& e) {
    p.push_back(std::string("identifier: ") + e.what());
  }
  for (const auto& s : learning_config.problems()) p.push_back("learning." + s);
  return p;
}

FnnModel FnnFeedControllerConfig::default_model() const {
  return make_default_model(controller_shape(*this),
                            {kUniverse / error_range_n, kUniverse / error_rate_range_n_per_s},
                            {output_gain_pct});
}

FnnFeedController::FnnFeedController(const FnnFeedControllerConfig& config)
    : config_(validated(config)),
      network_(controller_shape(config_), config_.default_model().params),
      learner_(network_, config_.learning_config),
      we_initial_(network_.params().we),
      good_params_(network_.params()),
      identifier_(config_.identifier) {}

std::string_view FnnFeedController::name() const noexcept {
  return config_.learning ? "fnn" : "fuzzy";
}

void FnnFeedController::reset(double override_pct) noexcept {
  have_last_force_ = false;
  command_pct_ = override_pct;
  have_command_ = std::isfinite(override_pct);
  history_count_ = 0;
}

double FnnFeedController::estimate_gain(const FeedControlInput& in) noexcept {
  if (config_.gain_source == GainSource::kIdentifier) {
    // The identifier sees what the loop sees: the override the CNC applied
    // (its delay line advances in air too), the conditioned force, dt, and
    // whether the force is a cut's. It rejects NaN/inf and outliers itself.
    identifier_.update({in.applied_override_pct, in.force_n, in.dt_s, in.learning_allowed});
    return identifier_.valid() ? identifier_.gain_n_per_pct() : 0.0;
  }
  // Secant: only in a cut, from a finite positive override.
  if (!in.learning_allowed || !std::isfinite(in.applied_override_pct) || !(in.applied_override_pct > 0.0) ||
      !std::isfinite(in.reference_n) || !(in.reference_n > 0.0) || !(in.dt_s > 0.0)) {
    return 0.0;
  }
  if (!have_secant_override_) {
    secant_override_pct_ = in.applied_override_pct;
    have_secant_override_ = true;
  } else {
    secant_override_pct_ += (1.0 - std::exp(-in.dt_s / config_.secant_time_constant_s)) *
                            (in.applied_override_pct - secant_override_pct_);
  }
  return config_.secant_exponent * in.reference_n / secant_override_pct_;
}

void FnnFeedController::schedule_gain(const FeedControlInput& in) noexcept {
  const double g = estimate_gain(in);
  if (!(g > 0.0) || !std::isfinite(g) || !(in.dt_s > 0.0)) return;  // no valid estimate: hold the last scale
  gain_n_per_pct_ = g;
  const double target =
      std::clamp(config_.reference_gain_n_per_pct / g, config_.gain_scale_min, config_.gain_scale_max);
  const double max_step = config_.gain_scale_rate_per_s * in.dt_s;
  gain_scale_ *= std::exp(std::clamp(std::log(target / gain_scale_), -max_step, max_step));
}

FeedControlOutput FnnFeedController::step(const FeedControlInput& in) noexcept {
  FeedControlOutput out;
  out.override_pct = in.applied_override_pct;
  last_bound_ = 0.0;
  if (config_.gain_scheduling) schedule_gain(in);
  if (!std::isfinite(in.force_n) || !std::isfinite(in.reference_n) ||
      !std::isfinite(in.applied_override_pct)) {
    // Hold: never move the feed on a value we cannot trust.
    out.flags |= kControllerFlagBadInput;
    if (!std::isfinite(out.override_pct)) out.override_pct = 0.0;
    have_last_force_ = false;
    have_command_ = false;
    return out;
  }
  const double e = in.force_n - in.reference_n;
  // ec: the rate of the force, optionally through a first-order low-pass
  // (error_rate_filter_s; 0, the default, is the raw difference: filtering it
  // alone made the hunting worse, docs/adaptation.md).
  double ec = 0.0;
  if (!have_last_force_) {
    filtered_force_n_ = in.force_n;
  } else if (in.dt_s > 0.0) {
    const double tf = config_.error_rate_filter_s;
    const double next =
        tf > 0.0 ? filtered_force_n_ + (1.0 - std::exp(-in.dt_s / tf)) * (in.force_n - filtered_force_n_) : in.force_n;
    ec = (next - filtered_force_n_) / in.dt_s;
    filtered_force_n_ = next;
  } else if (!(config_.error_rate_filter_s > 0.0)) {
    filtered_force_n_ = in.force_n;
  }
  last_force_n_ = in.force_n;
  have_last_force_ = true;
  // The network sees the error behind the wall (PI-like inside the band,
  // steeper beyond); the learner's teacher r below keeps the true error.
  x_(0) = error_behind_wall(e, in.reference_n, config_.error_wall_pct / 100.0, config_.error_wall_gain);
  x_(1) = ec;
  // Did the CNC carry out the last step's command? (No when the supervisor
  // clamped or slew-limited it, or the CNC is on feed hold.)
  const bool follows = have_command_ && std::abs(command_pct_ - in.applied_override_pct) <= config_.windup_tolerance_pct;
  if (history_count_ > 0) carried_out_[static_cast<std::size_t>(history_head_)] = follows;
  // Remember this input for delayed credit assignment.
  history_head_ = (history_head_ + 1) % (kMaxLearningDelay + 1);
  history_[static_cast<std::size_t>(history_head_)] = x_;
  carried_out_[static_cast<std::size_t>(history_head_)] = true;  // not known before the next step
  history_count_ = std::min(history_count_ + 1, kMaxLearningDelay + 1);

  const double r = e + config_.reference_time_constant_s * ec;
  const double learn_signal = -config_.feedback_error_gain_pct_per_n * r;
  out.cost = 0.5 * learn_signal * learn_signal;
  out.phase = LearningPhase::kFrozen;
  const int delay = config_.learning_delay_steps;
  const int idx = (history_head_ - delay + kMaxLearningDelay + 1) % (kMaxLearningDelay + 1);
  // Credit only a step whose command the machine carried out: while the
  // override sits at a limit the force says nothing about what the rule
  // should have asked for (at entry, the engagement still growing at 250 %
  // would teach "faster" to every rule that fired).
  const bool creditable = history_count_ > delay && carried_out_[static_cast<std::size_t>(idx)];
  if (config_.learning && in.learning_allowed && creditable) {
    network_.forward(history_[static_cast<std::size_t>(idx)]);
    out_err_(0) = learn_signal;
    const LearnResult lr = learner_.learn(network_, out_err_);
    last_bound_ = lr.bound;
    out.phase = lr.phase;
    out.flags |= lr.flags;
  } else if (config_.learning && in.learning_allowed) {
    out.phase = learner_.state().phase;
  }
  // The network's output is the override change at the reference gain g0;
  // gain_scale_ = g0 / g_hat makes it the same force change on this process.
  const double delta = gain_scale_ * network_.forward(x_)(0);
  if ((network_.forward_flags() & kForwardFlagBadInput) != 0) out.flags |= kControllerFlagBadInput;
  const double base = follows ? command_pct_ : in.applied_override_pct;
  command_pct_ = std::clamp(base + delta, 0.0, config_.override_max_pct);
  have_command_ = true;
  out.override_pct = command_pct_;
  return out;
}

void FnnFeedController::load_model(const FnnModel& model) {
  model.validate();
  // FnnShape's == compares the membership kind of each input (e, ec).
  if (!(model.shape == network_.shape())) {
    throw std::invalid_argument("model shape (" + std::to_string(model.shape.inputs) + " inputs, " +
                                std::to_string(model.shape.terms) + " terms, " +
                                std::to_string(model.shape.outputs) + " outputs, t-norm " +
                                std::string(to_string(model.shape.tnorm)) + ", membership " +
                                membership_list(model.shape) +
                                ") does not fit the feed controller (2 inputs, 7 terms, 1 output, t-norm " +
                                std::string(to_string(network_.shape().tnorm)) + ", membership " +
                                membership_list(network_.shape()) + ")");
  }
  network_.set_params(model.params);
  we_initial_ = model.we_initial;
  learner_.reset();
  learner_.set_state(model.learner);
  if (!model.covariance.empty()) learner_.mutable_rls(0).set_covariance(model.covariance[0]);
  good_params_ = network_.params();
}

FnnModel FnnFeedController::model() const {
  FnnModel m;
  m.shape = network_.shape();
  m.params = network_.params();
  m.we_initial = we_initial_;
  m.learner = learner_.state();
  m.covariance.push_back(learner_.rls(0).covariance());
  return m;
}

namespace {
bool same_size(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) noexcept {
  return a.rows() == b.rows() && a.cols() == b.cols();
}
bool same_size(const Eigen::VectorXd& a, const Eigen::VectorXd& b) noexcept { return a.size() == b.size(); }
}  // namespace

bool FnnFeedController::adopt_model(const FnnParams& params, const Eigen::MatrixXd& we_initial,
                                    const LearnerState& learner, const Eigen::MatrixXd& covariance) noexcept {
  const FnnParams& live = network_.params();
  const bool fits = same_size(params.wa, live.wa) && same_size(params.centre, live.centre) &&
                    same_size(params.sigma, live.sigma) && same_size(params.we, live.we) &&
                    same_size(params.wf, live.wf) && same_size(params.w23, live.w23) &&
                    same_size(params.fnn5_anchor, live.fnn5_anchor) && same_size(we_initial, we_initial_) &&
                    covariance.rows() == learner_.rls(0).size() && covariance.cols() == learner_.rls(0).size();
  if (!fits) return false;
  network_.mutable_params() = params;  // every member at once; equal sizes: no allocation
  we_initial_ = we_initial;
  learner_.reset();
  learner_.set_state(learner);
  (void)learner_.mutable_rls(0).assign_covariance(covariance);
  good_params_ = params;
  have_last_force_ = false;
  history_count_ = 0;
  return true;
}

void FnnFeedController::checkpoint() noexcept {
  // Every member at once, so no parameter can be left out (FNN5: w23 and the
  // eq. 22 anchors, so a restore is the checkpointed network bit for bit).
  // Same sizes since construction: Eigen copies without allocating.
  good_params_ = network_.params();
}

void FnnFeedController::restore_checkpoint() noexcept {
  network_.mutable_params() = good_params_;  // no re-location of FNN5 anchors: it could change the network
  learner_.reset();
  have_last_force_ = false;
  have_command_ = false;
  history_count_ = 0;
}

}  // namespace cncfnn::core
