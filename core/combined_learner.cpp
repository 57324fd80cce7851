#include "core/combined_learner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace cncfnn::core {

CombinedLearner::CombinedLearner(const FnnNetwork& network, const CombinedLearningConfig& config)
    : config_(config),
      reference_(network.params()),
      grad_(network.shape()),
      sens_(network.shape()),
      candidate_(network.shape()),
      seed_(Eigen::VectorXd::Zero(network.shape().outputs)),
      phi_(Eigen::VectorXd::Zero(network.rules())),
      delta_(Eigen::VectorXd::Zero(network.rules())) {
  config_.validate();
  // The centre guard needs room for every term of an input min_centre_gap
  // apart inside the universe (the same expression as its bound of centre 0).
  const int terms = network.shape().terms;
  if (kUniverse - config_.min_centre_gap * (terms - 1) < -kUniverse) {
    throw std::invalid_argument("CombinedLearningConfig: min_centre_gap = " + std::to_string(config_.min_centre_gap) +
                                ": must be at most " + std::to_string(2.0 * kUniverse / (terms - 1)) + " for " +
                                std::to_string(terms) + " terms (the universe's width " +
                                std::to_string(static_cast<int>(2.0 * kUniverse)) + " / (terms - 1))");
  }
  const int m = network.shape().outputs;
  rls_.reserve(static_cast<std::size_t>(m));
  jac_.reserve(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    rls_.emplace_back(network.rules(), config_.initial_covariance);
    jac_.emplace_back(network.shape());
  }
}

void CombinedLearner::reset() noexcept {
  state_ = LearnerState{};
  for (auto& r : rls_) r.reset();
}

void CombinedLearner::update_phase(double ef) noexcept {
  const auto& c = config_;
  switch (state_.phase) {
    case LearningPhase::kFrozen:
    case LearningPhase::kEbp:
      if (ef <= c.eps_ebp) state_.phase = LearningPhase::kSn;
      break;
    case LearningPhase::kSn:
      if (ef > c.back_to_ebp_factor * c.eps_ebp) {
        state_.phase = LearningPhase::kEbp;
      } else if (ef <= c.eps_sn) {
        state_.phase = LearningPhase::kConverged;
      }
      break;
    case LearningPhase::kConverged:
      if (ef > c.back_to_ebp_factor * c.eps_ebp) {
        state_.phase = LearningPhase::kEbp;
      } else if (ef > c.resume_sn_factor * c.eps_sn) {
        state_.phase = LearningPhase::kSn;
      }
      break;
  }
}

LearnResult CombinedLearner::learn(FnnNetwork& network,
                                   const Eigen::Ref<const Eigen::VectorXd>& output_error) noexcept {
  const double cost = 0.5 * output_error.squaredNorm();
  if (!std::isfinite(cost)) {
    LearnResult r;
    r.phase = state_.phase;
    r.cost_filtered = state_.cost_filtered;
    r.flags = kControllerFlagUpdateRejected | kControllerFlagBadInput;
    return r;
  }
  // The first step seeds the filter so that a warm start does not see E_f = 0.
  state_.cost_filtered = state_.updates == 0
                             ? cost
                             : state_.cost_filtered + config_.cost_filter * (cost - state_.cost_filtered);
  update_phase(state_.cost_filtered);
  LearnResult r;
  switch (state_.phase) {
    case LearningPhase::kFrozen:
    case LearningPhase::kEbp: r = ebp_step(network, output_error); break;
    case LearningPhase::kSn: r = sn_step(network, output_error); break;
    case LearningPhase::kConverged: r.phase = LearningPhase::kConverged; break;
  }
  ++state_.updates;
  r.cost = cost;
  r.cost_filtered = state_.cost_filtered;
  return r;
}

LearnResult CombinedLearner::ebp_step(FnnNetwork& network,
                                      const Eigen::Ref<const Eigen::VectorXd>& e) noexcept {
  LearnResult r;
  r.phase = LearningPhase::kEbp;
  const int m = network.shape().outputs;
  const double cost = 0.5 * e.squaredNorm();
  // Jacobian rows d o_k / d w, one backward pass per output.
  for (int k = 0; k < m; ++k) {
    seed_.setZero();
    seed_(k) = 1.0;
    network.backward(seed_, jac_[static_cast<std::size_t>(k)]);
  }
  // dJ/dw = sum_k dJ/do_k * do_k/dw, with dJ/do_k = -e_k (quadratic) or -E e_k (quartic).
  const double cost_weight = config_.cost == CostKind::kQuartic ? cost : 1.0;
  grad_.set_zero();
  sens_.set_zero();
  for (int k = 0; k < m; ++k) {
    const FnnParams& j = jac_[static_cast<std::size_t>(k)];
    const double w = -cost_weight * e(k);
    grad_.wa += w * j.wa;
    grad_.centre += w * j.centre;
    grad_.sigma += w * j.sigma;
    grad_.wf += w * j.wf;
    grad_.w23 += w * j.w23;  // 0 x 0 for Gaussian terms
    if (config_.cost == CostKind::kQuadratic) {
      sens_.wa += j.wa.cwiseAbs2();
      sens_.centre += j.centre.cwiseAbs2();
      sens_.sigma += j.sigma.cwiseAbs2();
      sens_.wf += j.wf.cwiseAbs2();
      sens_.w23 += j.w23.cwiseAbs2();
    }
  }
  if (config_.cost == CostKind::kQuartic) {
    // dE/dw = grad / E (dJ/dw = E dE/dw); s_p = (dE/dw_p)^2.
    if (cost == 0.0) return r;
    sens_.wa = (grad_.wa / cost).cwiseAbs2();
    sens_.centre = (grad_.centre / cost).cwiseAbs2();
    sens_.sigma = (grad_.sigma / cost).cwiseAbs2();
    sens_.wf = (grad_.wf / cost).cwiseAbs2();
    sens_.w23 = (grad_.w23 / cost).cwiseAbs2();
  }
  // Rates per group; B = sum_p eta_p s_p.
  double eta_wa = config_.eta_wa, eta_c = config_.eta_centre;
  double eta_s = config_.eta_sigma, eta_f = config_.eta_wf, eta_w = config_.eta_w23;
  if (config_.rate_mode == RateMode::kOptimal) {
    const double weighted = config_.weight_wa * sens_.wa.sum() +
                            config_.weight_centre * sens_.centre.sum() +
                            config_.weight_sigma * sens_.sigma.sum() + config_.weight_wf * sens_.wf.sum() +
                            config_.weight_w23 * sens_.w23.sum();
    if (!(weighted > 0.0) || !std::isfinite(weighted)) return r;  // nothing to learn from
    const double alpha = config_.step_fraction / weighted;
    eta_wa = alpha * config_.weight_wa;
    eta_c = alpha * config_.weight_centre;
    eta_s = alpha * config_.weight_sigma;
    eta_f = alpha * config_.weight_wf;
    eta_w = alpha * config_.weight_w23;
  }
  double bound = eta_wa * sens_.wa.sum() + eta_c * sens_.centre.sum() + eta_s * sens_.sigma.sum() +
                 eta_f * sens_.wf.sum() + eta_w * sens_.w23.sum();
  if (!std::isfinite(bound)) {
    r.flags |= kControllerFlagUpdateRejected;
    return r;
  }
  if (bound > config_.max_step_fraction) {
    const double scale = config_.max_step_fraction / bound;
    eta_wa *= scale;
    eta_c *= scale;
    eta_s *= scale;
    eta_f *= scale;
    eta_w *= scale;
    bound = config_.max_step_fraction;
    r.flags |= kControllerFlagRateLimited;
  }
  const FnnParams& now = network.params();
  candidate_.wa = now.wa - eta_wa * grad_.wa;
  candidate_.centre = now.centre - eta_c * grad_.centre;
  candidate_.sigma = now.sigma - eta_s * grad_.sigma;
  candidate_.wf = now.wf - eta_f * grad_.wf;
  candidate_.we = now.we;
  candidate_.w23 = now.w23 - eta_w * grad_.w23;
  candidate_.fnn5_anchor = now.fnn5_anchor;  // not trained; re-located below (equal sizes: no allocation)
  r.flags |= apply_guards(candidate_);
  if (!candidate_.all_finite()) {
    r.flags |= kControllerFlagUpdateRejected;
    return r;
  }
  std::swap(candidate_, network.mutable_params());
  if (network.fnn5_term_count() > 0 && eta_w > 0.0) {
    // Keep eq. (22) current: the moved weights may have moved a term's extrema.
    const int count = network.fnn5_term_count();
    const int term = state_.fnn5_next_term > 0 ? state_.fnn5_next_term % count : 0;
    network.refresh_fnn5_extrema(term);
    state_.fnn5_next_term = (term + 1) % count;
  }
  r.bound = bound;
  r.updated = true;
  return r;
}

LearnResult CombinedLearner::sn_step(FnnNetwork& network,
                                     const Eigen::Ref<const Eigen::VectorXd>& e) noexcept {
  LearnResult r;
  r.phase = LearningPhase::kSn;
  FnnParams& p = network.mutable_params();
  const int m = network.shape().outputs;
  for (int k = 0; k < m; ++k) {
    // o_k = (wf_k p)' We_k: regressor wf_k p (eq. 35's wf^2 P P' comes from it).
    phi_ = p.wf(k) * network.normalized_firing();
    const std::uint32_t f = rls_[static_cast<std::size_t>(k)].update(
        phi_, e(k), config_.forgetting, config_.max_covariance_trace, delta_);
    if ((f & kRlsFlagReset) != 0) r.flags |= kControllerFlagUpdateRejected;
    if ((f & kRlsFlagForgettingSuspended) != 0) r.flags |= kControllerFlagRateLimited;
    if ((f & (kRlsFlagReset | kRlsFlagSkipped)) != 0) continue;
    if (!delta_.allFinite()) {
      rls_[static_cast<std::size_t>(k)].reset();
      r.flags |= kControllerFlagUpdateRejected;
      continue;
    }
    const double lim = config_.consequent_limit;
    const double trust = config_.consequent_trust_region;
    for (int l = 0; l < network.rules(); ++l) {
      const double v = p.we(k, l) + delta_(l);
      const double ref = reference_.we(k, l);
      const double c = std::clamp(std::clamp(v, ref - trust, ref + trust), -lim, lim);
      if (c != v) r.flags |= kControllerFlagParamClamped;
      p.we(k, l) = c;
    }
    r.updated = true;
  }
  return r;
}

std::uint32_t CombinedLearner::apply_guards(FnnParams& p) const noexcept {
  bool clamped = false;
  auto clamp_to = [&clamped](double v, double lo, double hi) {
    const double c = std::clamp(v, lo, hi);
    if (c != v) clamped = true;
    return c;
  };
  const int n = static_cast<int>(p.centre.rows());
  const int t = static_cast<int>(p.centre.cols());
  const double gap = config_.min_centre_gap;
  const double trust = config_.centre_trust_region;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < t; ++j) {
      const double s_ref = reference_.sigma(i, j);
      p.sigma(i, j) = clamp_to(p.sigma(i, j), std::max(config_.min_sigma, config_.width_ratio_min * s_ref),
                               std::max(config_.min_sigma, config_.width_ratio_max * s_ref));
      const double c_ref = reference_.centre(i, j);
      p.centre(i, j) = clamp_to(p.centre(i, j), c_ref - trust, c_ref + trust);
    }
    // Centres ordered at least `gap` apart inside [-U, U] (after the trust
    // region: where the two disagree the order wins). The set is not empty
    // since gap (t - 1) <= 2U (checked when the learner is built). Sweep up:
    // centre j at least gap above centre j-1 and at most U - gap (t-1-j), so
    // the t-1-j centres above it still fit below U (lo <= hi then holds; an
    // ulp of rounding is taken from the gap, never from the universe). Sweep
    // down: at most gap below centre j+1. Only centres that break the order
    // move. (The Euclidean projection onto the set, isotonic regression,
    // moves both sides of a violation; tried, it made
    // QuadraticCostConvergesFasterThanThePapersQuarticCost take 22207 steps
    // instead of 2417.)
    p.centre(i, 0) = clamp_to(p.centre(i, 0), -kUniverse, kUniverse - gap * (t - 1));
    for (int j = 1; j < t; ++j) {
      const double hi = kUniverse - gap * (t - 1 - j);
      p.centre(i, j) = clamp_to(p.centre(i, j), std::min(p.centre(i, j - 1) + gap, hi), hi);
    }
    for (int j = t - 2; j >= 0; --j) {
      p.centre(i, j) = clamp_to(p.centre(i, j), -kUniverse, std::max(p.centre(i, j + 1) - gap, -kUniverse));
    }
    const double a = config_.gain_ratio_min * reference_.wa(i);
    const double b = config_.gain_ratio_max * reference_.wa(i);
    p.wa(i) = clamp_to(p.wa(i), std::min(a, b), std::max(a, b));
  }
  for (int k = 0; k < static_cast<int>(p.wf.size()); ++k) {
    const double a = config_.gain_ratio_min * reference_.wf(k);
    const double b = config_.gain_ratio_max * reference_.wf(k);
    p.wf(k) = clamp_to(p.wf(k), std::min(a, b), std::max(a, b));
  }
  return clamped ? kControllerFlagParamClamped : kControllerFlagNone;
}

}  // namespace cncfnn::core
