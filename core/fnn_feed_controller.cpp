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
  c.centre_trust_region = 0.5;
  c.width_ratio_min = 0.7;
  c.width_ratio_max = 1.5;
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
      good_params_(network_.params()) {}

std::string_view FnnFeedController::name() const noexcept {
  return config_.learning ? "fnn" : "fuzzy";
}

void FnnFeedController::reset(double override_pct) noexcept {
  have_last_force_ = false;
  command_pct_ = override_pct;
  have_command_ = std::isfinite(override_pct);
  history_count_ = 0;
}

FeedControlOutput FnnFeedController::step(const FeedControlInput& in) noexcept {
  FeedControlOutput out;
  out.override_pct = in.applied_override_pct;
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
  const double ec = have_last_force_ && in.dt_s > 0.0 ? (in.force_n - last_force_n_) / in.dt_s : 0.0;
  last_force_n_ = in.force_n;
  have_last_force_ = true;
  x_(0) = e;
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
    out.phase = lr.phase;
    out.flags |= lr.flags;
  } else if (config_.learning && in.learning_allowed) {
    out.phase = learner_.state().phase;
  }
  const double delta = network_.forward(x_)(0);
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
