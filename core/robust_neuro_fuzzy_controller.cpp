#include "core/robust_neuro_fuzzy_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/consequent_membership.hpp"
#include "core/feed_controller.hpp"
#include "core/riccati_lyapunov.hpp"

namespace cncfnn::core {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) {
    throw std::invalid_argument("RobustNfcConfig: " + message);
  }
}

bool is_hurwitz(const Eigen::VectorXd& alpha) {
  const Eigen::MatrixXd a = error_dynamics_matrix(alpha);
  const Eigen::VectorXcd ev = a.eigenvalues();
  return (ev.real().array() < 0.0).all();
}

bool is_positive_definite(const Eigen::MatrixXd& q) {
  if (!q.isApprox(q.transpose(), 1e-12)) {
    return false;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(q);
  return llt.info() == Eigen::Success;
}

std::string idx(const char* name, Eigen::Index i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

void validate(const RobustNfcConfig& c) {
  const Eigen::Index m = c.relative_degree.size();
  require(m >= 1, "relative_degree must have at least one output");
  require((c.relative_degree.array() >= 1).all(), "relative_degree: every r_i must be >= 1");
  const Eigen::Index n = c.relative_degree.sum();
  const Eigen::Index rules = c.rule_centres.rows();
  require(rules >= 1, "rule_centres must have at least one rule");
  require(c.rule_centres.cols() == n, "rule_centres must have n = sum r_i = " +
                                          std::to_string(n) + " columns");
  require(c.rule_curvatures.rows() == rules && c.rule_curvatures.cols() == n,
          "rule_curvatures must have the shape of rule_centres");
  require(c.rule_centres.allFinite(), "rule_centres must be finite");
  require(c.rule_curvatures.allFinite() && (c.rule_curvatures.array() > 0.0).all(),
          "rule_curvatures must be finite and > 0");
  require(static_cast<Eigen::Index>(c.alpha.size()) == m, "alpha needs one vector per output");
  require(static_cast<Eigen::Index>(c.q.size()) == m, "q needs one matrix per output");
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Index r = c.relative_degree(i);
    require(c.alpha[i].size() == r, idx("alpha", i) + " must have length r_i = " + std::to_string(r));
    require(c.alpha[i].allFinite() && is_hurwitz(c.alpha[i]),
            idx("alpha", i) + " must give a Hurwitz polynomial");
    require(c.q[i].rows() == r && c.q[i].cols() == r && c.q[i].allFinite() &&
                is_positive_definite(c.q[i]),
            idx("q", i) + " must be symmetric positive definite, r_i x r_i");
  }
  require(c.theta_rate.size() == m && c.theta_rate.allFinite() && (c.theta_rate.array() >= 0.0).all(),
          "theta_rate must have m finite values >= 0");
  require(c.omega_rate.rows() == m && c.omega_rate.cols() == m && c.omega_rate.allFinite() &&
              (c.omega_rate.array() >= 0.0).all(),
          "omega_rate must be m x m, finite, >= 0");
  require(c.vartheta_rate.size() == m && c.vartheta_rate.allFinite() &&
              (c.vartheta_rate.array() >= 0.0).all(),
          "vartheta_rate must have m finite values >= 0");
  require(c.input_limit.size() == m && !c.input_limit.hasNaN() && (c.input_limit.array() > 0.0).all(),
          "input_limit must have m values > 0 (inf allowed)");
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(positive(c.rho), "rho must be finite and > 0, got " + std::to_string(c.rho));
  require(non_negative(c.sigma_theta), "sigma_theta must be finite and >= 0");
  require(non_negative(c.sigma_vartheta), "sigma_vartheta must be finite and >= 0");
  require(positive(c.tanh_width), "tanh_width (epsilon) must be finite and > 0");
  require(non_negative(c.dead_zone), "dead_zone (d0) must be finite and >= 0");
  require(positive(c.theta_max), "theta_max must be finite and > 0");
  require(positive(c.omega_max), "omega_max must be finite and > 0");
  require(positive(c.vartheta_max), "vartheta_max must be finite and > 0");
  require(positive(c.boundary_layer), "boundary_layer must be finite and > 0");
  require(positive(c.min_rcond) && c.min_rcond < 1.0, "min_rcond must be in (0, 1)");
}

// Clamps a block to the outer edge of its boundary layer; only round-off of
// the Euler step can carry it there, the smooth projection stops it before.
bool clamp_norm(Eigen::Ref<Eigen::VectorXd> block, double limit) noexcept {
  const double norm = block.norm();
  if (norm > limit) {
    block *= limit / norm;
    return true;
  }
  return false;
}

double one_norm(const Eigen::MatrixXd& a) noexcept {
  double best = 0.0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      sum += std::abs(a(i, j));
    }
    best = std::max(best, sum);
  }
  return best;
}

}  // namespace

RobustNeuroFuzzyController::RobustNeuroFuzzyController(RobustNfcConfig config)
    : config_(std::move(config)) {
  validate(config_);
  m_ = config_.relative_degree.size();
  n_ = config_.relative_degree.sum();
  rules_ = config_.rule_centres.rows();
  weights_ = rules_ + m_ * (rules_ + 1);
  state_offset_.resize(static_cast<std::size_t>(m_));
  Eigen::Index offset = 0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    state_offset_[static_cast<std::size_t>(i)] = offset;
    offset += config_.relative_degree(i);
    const Eigen::MatrixXd a = error_dynamics_matrix(config_.alpha[i]);
    if (config_.law == RobustAdaptationLaw::kGradient) {
      // Eq. (25): P A + A^T P + P b b^T P / rho^2 + Q = 0.
      const Eigen::Index r = config_.relative_degree(i);
      Eigen::MatrixXd s = Eigen::MatrixXd::Zero(r, r);
      s(r - 1, r - 1) = 1.0 / (config_.rho * config_.rho);
      try {
        p_.push_back(solve_continuous_riccati(a, s, config_.q[i]));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error("RobustNeuroFuzzyController: output " + std::to_string(i) +
                                 ", Riccati-like equation (25) with rho = " +
                                 std::to_string(config_.rho) + ": " + e.what());
      }
    } else {
      p_.push_back(solve_continuous_lyapunov(a, config_.q[i]));
    }
    if (!is_positive_definite(p_.back())) {
      throw std::runtime_error("RobustNeuroFuzzyController: P for output " + std::to_string(i) +
                               " is not positive definite");
    }
  }
  params_.weights = Eigen::MatrixXd::Zero(weights_, m_);
  params_.vartheta = Eigen::VectorXd::Zero(m_);
  centres_ = params_;
  activation_ = Eigen::VectorXd::Zero(rules_);
  g_basis_ = Eigen::VectorXd::Zero(rules_ + 1);
  error_ = Eigen::VectorXd::Zero(n_);
  s_ = Eigen::VectorXd::Zero(m_);
  f_hat_ = Eigen::VectorXd::Zero(m_);
  g_hat_ = Eigen::MatrixXd::Zero(m_, m_);
  v_ = Eigen::VectorXd::Zero(m_);
  a_lr_ = Eigen::VectorXd::Zero(m_);
  last_u_ = Eigen::VectorXd::Zero(m_);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(m_);
  gram_ = Eigen::MatrixXd::Zero(m_, m_);
  inverse_ = Eigen::MatrixXd::Zero(m_, m_);
  identity_ = Eigen::MatrixXd::Identity(m_, m_);
  // Sized by a factorisation, not by moving LLT(m_) in: Eigen's sizing
  // constructor leaves its ComputationInfo unset, and the move read it (UBSan).
  llt_.compute(identity_);
  rhs_ = Eigen::VectorXd::Zero(m_);
  regressor_ = Eigen::VectorXd::Zero(weights_);
  gradient_ = Eigen::VectorXd::Zero(weights_);
  candidate_ = Eigen::MatrixXd::Zero(weights_, m_);
  candidate_vartheta_ = Eigen::VectorXd::Zero(m_);
}

void RobustNeuroFuzzyController::set_parameters(const RobustNfcParameters& parameters) {
  if (parameters.weights.rows() != weights_ || parameters.weights.cols() != m_) {
    throw std::invalid_argument("RobustNeuroFuzzyController::set_parameters: weights must be " +
                                std::to_string(weights_) + "x" + std::to_string(m_));
  }
  if (parameters.vartheta.size() != m_) {
    throw std::invalid_argument("RobustNeuroFuzzyController::set_parameters: vartheta must have " +
                                std::to_string(m_) + " values");
  }
  if (!parameters.weights.allFinite() || !parameters.vartheta.allFinite()) {
    throw std::invalid_argument("RobustNeuroFuzzyController::set_parameters: NaN or inf parameter");
  }
  params_ = parameters;
  if (config_.fixed_ts_credit) {
    for (Eigen::Index i = 0; i < m_; ++i) {
      params_.weights(ts_credit_index(i), i) = 1.0;
    }
  }
  centres_ = params_;
}

void RobustNeuroFuzzyController::compute_activations(
    const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  f_lr_ = 0.0;
  for (Eigen::Index j = 0; j < rules_; ++j) {
    double exponent = 0.0;
    for (Eigen::Index k = 0; k < n_; ++k) {
      const double d = x(k) - config_.rule_centres(j, k);
      exponent += d * d / config_.rule_curvatures(j, k);
    }
    const double a = std::exp(-exponent);
    activation_(j) = a;
    g_basis_(j) = a;
    f_lr_ += spread_basis(a);
  }
  g_basis_(rules_) = 1.0;  // rule N+1: a^(N+1) -> infinity, always fired
}

void RobustNeuroFuzzyController::compute_model() noexcept {
  for (Eigen::Index i = 0; i < m_; ++i) {
    // f^_i = theta_i^T f_theta with f_theta = -A.
    f_hat_(i) = -params_.weights.col(i).head(rules_).dot(activation_);
    for (Eigen::Index j = 0; j < m_; ++j) {
      g_hat_(i, j) = params_.weights.col(i).segment(rules_ + j * (rules_ + 1), rules_ + 1).dot(g_basis_);
    }
  }
}

void RobustNeuroFuzzyController::estimate_model(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                Eigen::Ref<Eigen::VectorXd> f_hat,
                                                Eigen::Ref<Eigen::MatrixXd> g_hat) noexcept {
  compute_activations(x);
  compute_model();
  f_hat = f_hat_;
  g_hat = g_hat_;
}

std::uint32_t RobustNeuroFuzzyController::solve_input(Eigen::Ref<Eigen::VectorXd> u) noexcept {
  std::uint32_t flags = 0;
  lu_.compute(g_hat_);
  // Exact 1-norm reciprocal condition from the explicit inverse (m is small;
  // Eigen's rcond() estimator allocates).
  inverse_ = lu_.solve(identity_);
  const double rcond = 1.0 / (one_norm(g_hat_) * one_norm(inverse_));
  if (std::isfinite(rcond) && rcond >= config_.min_rcond) {
    u = lu_.solve(v_);
  } else {
    // Damped least squares: (G^T G + lambda^2 I) u = G^T v keeps u finite
    // and bounded while the estimate G^ passes near singularity.
    const double g_norm = g_hat_.norm();
    const double lambda2 = config_.min_rcond * std::max(g_norm * g_norm, 1e-12);
    gram_.noalias() = g_hat_.transpose() * g_hat_;
    gram_.diagonal().array() += lambda2;
    rhs_.noalias() = g_hat_.transpose() * v_;
    llt_.compute(gram_);
    u = llt_.solve(rhs_);
    flags |= kRobustNfcFlagRegularised;
  }
  if (!u.allFinite()) {
    u = last_u_;
    flags |= kControllerFlagUpdateRejected;
  }
  for (Eigen::Index i = 0; i < m_; ++i) {
    const double lim = config_.input_limit(i);
    if (std::abs(u(i)) > lim) {
      u(i) = std::copysign(lim, u(i));
      flags |= kRobustNfcFlagSaturated;
    }
  }
  return flags;
}

std::uint32_t RobustNeuroFuzzyController::project_block(Eigen::Index i, Eigen::Index offset,
                                                        Eigen::Index length, double rate,
                                                        double radius, double dt_s) noexcept {
  std::uint32_t flags = 0;
  const auto theta = params_.weights.col(i).segment(offset, length);
  auto update = gradient_.segment(offset, length);
  update *= rate;
  // Smooth projection (24)/(28): inside the boundary layer remove the share
  // d of the outward normal component. The block's rate is one scalar, so the
  // Euclidean normal is also the normal in the R-weighted metric of V.
  const double norm = theta.norm();
  if (norm > radius) {
    const double outward = theta.dot(update);
    if (outward > 0.0) {
      const double d = std::min(1.0, (norm - radius) / config_.boundary_layer);
      update -= (d * outward / (norm * norm)) * theta;
      flags |= kRobustNfcFlagProjectionActive;
    }
  }
  auto next = candidate_.col(i).segment(offset, length);
  next = theta + dt_s * update;
  if (!next.allFinite() || !std::isfinite(next.squaredNorm())) {
    return flags | kControllerFlagUpdateRejected;  // the caller keeps the last good parameters
  }
  if (clamp_norm(next, radius + config_.boundary_layer)) {
    flags |= kControllerFlagParamClamped;
  }
  return flags;
}

std::uint32_t RobustNeuroFuzzyController::adapt(const Eigen::Ref<const Eigen::VectorXd>& u,
                                                double dt_s) noexcept {
  const bool robust = config_.law == RobustAdaptationLaw::kRobust;
  std::uint32_t flags = 0;
  // Regressor w of eq. (22): [f_theta; g_omega u_1; ..; g_omega u_m].
  regressor_.head(rules_) = -activation_;
  for (Eigen::Index j = 0; j < m_; ++j) {
    regressor_.segment(rules_ + j * (rules_ + 1), rules_ + 1) = g_basis_ * u(j);
  }
  const double eps = config_.tanh_width;
  for (Eigen::Index i = 0; i < m_; ++i) {
    gradient_ = regressor_ * s_(i);
    if (robust) {
      gradient_ -= config_.sigma_theta * (params_.weights.col(i) - centres_.weights.col(i));
    }
    flags |= project_block(i, 0, rules_, config_.theta_rate(i), config_.theta_max, dt_s);
    for (Eigen::Index j = 0; j < m_; ++j) {
      flags |= project_block(i, rules_ + j * (rules_ + 1), rules_ + 1, config_.omega_rate(i, j),
                             config_.omega_max, dt_s);
    }
    if (config_.fixed_ts_credit) {
      candidate_(ts_credit_index(i), i) = 1.0;
    }
    const double vt = params_.vartheta(i);
    double next_vt = vt;
    if (robust) {
      // Eqs. (29)-(31).
      const double w_prime = f_lr_ * std::tanh(s_(i) * f_lr_ / eps);
      double upd = config_.vartheta_rate(i) *
                   (w_prime * s_(i) - config_.sigma_vartheta * (vt - centres_.vartheta(i)));
      if (std::abs(vt) > config_.vartheta_max && vt * upd > 0.0) {
        const double d = std::min(1.0, (std::abs(vt) - config_.vartheta_max) / config_.boundary_layer);
        upd *= 1.0 - d;
        flags |= kRobustNfcFlagProjectionActive;
      }
      next_vt = vt + dt_s * upd;
      const double outer = config_.vartheta_max + config_.boundary_layer;
      if (std::abs(next_vt) > outer) {
        next_vt = std::copysign(outer, next_vt);
        flags |= kControllerFlagParamClamped;
      }
    }
    candidate_vartheta_(i) = next_vt;
  }
  if ((flags & kControllerFlagUpdateRejected) != 0 || !candidate_.allFinite() ||
      !candidate_vartheta_.allFinite()) {
    return flags | kControllerFlagUpdateRejected;  // keep the last good parameters
  }
  params_.weights = candidate_;
  params_.vartheta = candidate_vartheta_;
  return flags;
}

RobustNfcStepResult RobustNeuroFuzzyController::step(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& reference,
    double dt_s, bool adapt_now, Eigen::Ref<Eigen::VectorXd> u) noexcept {
  RobustNfcStepResult result;
  if (x.size() != n_ || reference.size() != n_ + m_ || u.size() != m_ || !x.allFinite() ||
      !reference.allFinite()) {
    if (u.size() == m_) {
      u = last_u_;
    }
    result.flags |= kControllerFlagBadInput;
    return result;
  }
  compute_activations(x);
  compute_model();
  result.spread_basis_sum = f_lr_;
  const bool robust = config_.law == RobustAdaptationLaw::kRobust;
  double dead_zone_measure = 0.0;
  for (Eigen::Index i = 0; i < m_; ++i) {
    const Eigen::Index r = config_.relative_degree(i);
    const Eigen::Index xo = state_offset_[static_cast<std::size_t>(i)];
    const Eigen::Index ro = xo + i;  // reference block of output i has r_i + 1 values
    error_.segment(xo, r) = x.segment(xo, r) - reference.segment(ro, r);
    s_(i) = p_[static_cast<std::size_t>(i)].row(r - 1).dot(error_.segment(xo, r));
    dead_zone_measure += s_(i) * s_(i);
    const double c_prime = reference(ro + r) - config_.alpha[i].dot(error_.segment(xo, r));  // eq. (9)
    a_lr_(i) = robust ? params_.vartheta(i) * std::tanh(s_(i) * f_lr_ / config_.tanh_width) : 0.0;
    v_(i) = -f_hat_(i) + c_prime - a_lr_(i) * f_lr_;
  }
  result.flags |= solve_input(u);
  last_u_ = u;
  if (!(std::isfinite(dt_s) && dt_s >= 0.0)) {
    result.flags |= kControllerFlagBadInput;
    return result;
  }
  if (!adapt_now || dt_s == 0.0) {
    return result;
  }
  if (dead_zone_measure <= config_.dead_zone * config_.dead_zone) {
    result.flags |= kRobustNfcFlagDeadZone;
    return result;
  }
  result.flags |= adapt(u, dt_s);
  return result;
}

Eigen::MatrixXd decoupling_matrix(const Eigen::MatrixXd& g_hat) {
  if (g_hat.rows() != g_hat.cols() || g_hat.rows() < 1 || !g_hat.allFinite()) {
    throw std::invalid_argument("decoupling_matrix: G^ must be square, finite, non-empty");
  }
  Eigen::MatrixXd c_hat = g_hat;
  c_hat.diagonal().setZero();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(g_hat);
  if (!lu.isInvertible()) {
    throw std::invalid_argument("decoupling_matrix: G^ is singular");
  }
  return -lu.solve(c_hat);
}

RobustNfcParameters fit_parameters_least_squares(const RobustNeuroFuzzyController& controller,
                                                 const std::vector<Eigen::VectorXd>& states,
                                                 const std::vector<Eigen::VectorXd>& f_samples,
                                                 const std::vector<Eigen::MatrixXd>& g_samples,
                                                 double ridge) {
  const Eigen::Index m = controller.num_outputs();
  const Eigen::Index n = controller.num_states();
  const Eigen::Index rules = controller.num_rules();
  const auto k = static_cast<Eigen::Index>(states.size());
  if (k < 1 || static_cast<Eigen::Index>(f_samples.size()) != k ||
      static_cast<Eigen::Index>(g_samples.size()) != k) {
    throw std::invalid_argument("fit_parameters_least_squares: need equally many (>= 1) states, f and G samples");
  }
  if (!(std::isfinite(ridge) && ridge >= 0.0)) {
    throw std::invalid_argument("fit_parameters_least_squares: ridge must be finite and >= 0");
  }
  const RobustNfcConfig& c = controller.config();
  Eigen::MatrixXd phi_f(k, rules);
  Eigen::MatrixXd phi_g(k, rules + 1);
  for (Eigen::Index s = 0; s < k; ++s) {
    const auto& x = states[static_cast<std::size_t>(s)];
    if (x.size() != n || f_samples[static_cast<std::size_t>(s)].size() != m ||
        g_samples[static_cast<std::size_t>(s)].rows() != m ||
        g_samples[static_cast<std::size_t>(s)].cols() != m) {
      throw std::invalid_argument("fit_parameters_least_squares: sample " + std::to_string(s) +
                                  " has the wrong size");
    }
    for (Eigen::Index j = 0; j < rules; ++j) {
      double exponent = 0.0;
      for (Eigen::Index d = 0; d < n; ++d) {
        const double diff = x(d) - c.rule_centres(j, d);
        exponent += diff * diff / c.rule_curvatures(j, d);
      }
      phi_f(s, j) = -std::exp(-exponent);
      phi_g(s, j) = std::exp(-exponent);
    }
    phi_g(s, rules) = 1.0;
  }
  // Dual (kernel) form of ridge regression, well posed with K < N unknowns
  // per equation; ridge = 0 gives the minimum-norm interpolant.
  auto solve = [ridge](const Eigen::MatrixXd& phi, const Eigen::VectorXd& y) {
    Eigen::MatrixXd gram = phi * phi.transpose();
    gram.diagonal().array() += ridge;
    return Eigen::VectorXd(phi.transpose() * gram.completeOrthogonalDecomposition().solve(y));
  };
  RobustNfcParameters out;
  out.weights = Eigen::MatrixXd::Zero(controller.num_weights(), m);
  out.vartheta = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd y(k);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index s = 0; s < k; ++s) {
      y(s) = f_samples[static_cast<std::size_t>(s)](i);
    }
    out.weights.col(i).head(rules) = solve(phi_f, y);
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index s = 0; s < k; ++s) {
        y(s) = g_samples[static_cast<std::size_t>(s)](i, j);
      }
      if (c.fixed_ts_credit && i == j) {
        // omega_ii^(N+1) = 1: fit the rule weights to g_ii - 1.
        y.array() -= 1.0;
        out.weights.col(i).segment(rules + j * (rules + 1), rules) = solve(phi_g.leftCols(rules), y);
        out.weights(controller.ts_credit_index(i), i) = 1.0;
      } else {
        out.weights.col(i).segment(rules + j * (rules + 1), rules + 1) = solve(phi_g, y);
      }
    }
  }
  if (!out.weights.allFinite()) {
    throw std::invalid_argument("fit_parameters_least_squares: the fit is not finite");
  }
  return out;
}

void make_grid_rules(const Eigen::VectorXd& term_centres, double curvature, Eigen::Index num_states,
                     Eigen::MatrixXd& centres, Eigen::MatrixXd& curvatures) {
  const Eigen::Index t = term_centres.size();
  if (t < 1 || num_states < 1 || !(std::isfinite(curvature) && curvature > 0.0)) {
    throw std::invalid_argument("make_grid_rules: need >= 1 term, >= 1 state and curvature > 0");
  }
  Eigen::Index rules = 1;
  for (Eigen::Index k = 0; k < num_states; ++k) {
    rules *= t;
  }
  centres.resize(rules, num_states);
  curvatures = Eigen::MatrixXd::Constant(rules, num_states, curvature);
  for (Eigen::Index j = 0; j < rules; ++j) {
    Eigen::Index rest = j;
    for (Eigen::Index k = num_states - 1; k >= 0; --k) {
      centres(j, k) = term_centres(rest % t);
      rest /= t;
    }
  }
}

}  // namespace cncfnn::core
