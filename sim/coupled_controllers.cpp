#include "sim/coupled_controllers.hpp"

#include <algorithm>
#include <cmath>

namespace cncfnn::sim {

namespace {

core::PiFeedControllerConfig pi_config(double kp, double ki, double min_pct, double max_pct) {
  core::PiFeedControllerConfig c;
  c.kp_pct_per_n = kp;
  c.ki_pct_per_n_s = ki;
  c.min_override_pct = min_pct;
  c.max_override_pct = max_pct;
  return c;
}

// PiFeedController raises its output when "force" is below "reference". The
// power loop passes kW (gains in % per kW); a loop whose override lowers its
// output (spindle -> force) passes both negated.
core::FeedControlInput loop_input(double measured, double reference, double applied_pct, double dt_s) {
  core::FeedControlInput in;
  in.force_n = measured;
  in.reference_n = reference;
  in.applied_override_pct = applied_pct;
  in.dt_s = dt_s;
  in.learning_allowed = false;
  return in;
}

}  // namespace

TwoLoopPiController::TwoLoopPiController(LoopPairing pairing, const PiPairSettings& g, const CoupledLoopSettings& loop)
    : pairing_(pairing),
      feed_(pairing == LoopPairing::kDiagonal
                ? pi_config(g.force_kp_pct_per_n, g.force_ki_pct_per_n_s, loop.feed_min_pct, loop.feed_max_pct)
                : pi_config(g.power_kp_pct_per_kw, g.power_ki_pct_per_kw_s, loop.feed_min_pct, loop.feed_max_pct)),
      spindle_(pairing == LoopPairing::kDiagonal
                   ? pi_config(g.power_kp_pct_per_kw, g.power_ki_pct_per_kw_s, loop.spindle_min_pct,
                               loop.spindle_max_pct)
                   : pi_config(g.force_kp_pct_per_n, g.force_ki_pct_per_n_s, loop.spindle_min_pct,
                               loop.spindle_max_pct)) {}

void TwoLoopPiController::reset(double feed_pct, double spindle_pct) noexcept {
  feed_.reset(feed_pct);
  spindle_.reset(spindle_pct);
}

CoupledOutput TwoLoopPiController::step(const CoupledInput& in) noexcept {
  const double p_kw = in.power_w * 1e-3;
  const double p_ref_kw = in.power_ref_w * 1e-3;
  core::FeedControlOutput f;
  core::FeedControlOutput s;
  if (pairing_ == LoopPairing::kDiagonal) {
    // Feed up raises the force; spindle up raises the power (through omega).
    f = feed_.step(loop_input(in.force_n, in.force_ref_n, in.applied_feed_pct, in.dt_s));
    s = spindle_.step(loop_input(p_kw, p_ref_kw, in.applied_spindle_pct, in.dt_s));
  } else {
    // Feed up raises the power; spindle up lowers the force (thinner chip).
    f = feed_.step(loop_input(p_kw, p_ref_kw, in.applied_feed_pct, in.dt_s));
    s = spindle_.step(loop_input(-in.force_n, -in.force_ref_n, in.applied_spindle_pct, in.dt_s));
  }
  return {f.override_pct, s.override_pct, f.flags | s.flags};
}

CutJacobian nominal_jacobian(const CoupledScenario& scenario) {
  const CutSegment& first = scenario.machine.geometry.segments().front();
  return cut_jacobian(scenario.machine, first.axial_depth_start_mm, first.radial_depth_mm, 100.0, 100.0);
}

namespace {

core::RobustNfcConfig robust_config(core::RobustAdaptationLaw law, const RobustCoupledSettings& r) {
  core::RobustNfcConfig c;
  c.relative_degree = Eigen::VectorXi::Ones(2);
  Eigen::VectorXd terms(static_cast<Eigen::Index>(r.term_centres.size()));
  for (Eigen::Index i = 0; i < terms.size(); ++i) terms(i) = r.term_centres[static_cast<std::size_t>(i)];
  core::make_grid_rules(terms, r.curvature, 2, c.rule_centres, c.rule_curvatures);
  c.alpha = {Eigen::VectorXd::Constant(1, r.alpha_per_s), Eigen::VectorXd::Constant(1, r.alpha_per_s)};
  c.law = law;
  c.q = {Eigen::MatrixXd::Constant(1, 1, r.q), Eigen::MatrixXd::Constant(1, 1, r.q)};
  c.rho = r.rho;
  c.theta_rate = Eigen::VectorXd::Constant(2, r.theta_rate);
  c.omega_rate = Eigen::MatrixXd::Constant(2, 2, r.omega_coupling_rate);
  c.omega_rate.diagonal().setConstant(r.omega_rate);
  c.vartheta_rate = Eigen::VectorXd::Constant(2, r.vartheta_rate);
  c.sigma_theta = r.sigma_theta;
  c.sigma_vartheta = r.sigma_vartheta;
  c.tanh_width = r.tanh_width;
  c.dead_zone = r.dead_zone;
  c.theta_max = r.theta_max;
  c.omega_max = r.omega_max;
  c.vartheta_max = r.vartheta_max;
  c.boundary_layer = r.boundary_layer;
  c.input_limit = Eigen::VectorXd::Constant(2, r.rate_limit_per_s);
  return c;
}

}  // namespace

RobustCoupledController::RobustCoupledController(core::RobustAdaptationLaw law, const CoupledScenario& scenario,
                                                 const CutJacobian& j, bool adaptive)
    : law_(law),
      adaptive_(adaptive),
      force_scale_n_(scenario.loop.reference_force_n),
      power_scale_w_(scenario.loop.reference_power_w),
      loop_(scenario.loop),
      windup_tolerance_pct_(scenario.robust.windup_tolerance_pct),
      adapt_delay_s_(scenario.robust.adapt_delay_s),
      rnfc_(robust_config(law, scenario.robust)) {
  // G^ starts at the nominal Jacobian of y = (F / F0, P / P0) in overrides as
  // fractions (100 x the per-percent gains), carried by the always-fired rule's
  // weights omega_ij^(N+1); the Gaussian rules and f^ start at zero.
  core::RobustNfcParameters p;
  p.weights = Eigen::MatrixXd::Zero(rnfc_.num_weights(), 2);
  p.vartheta = Eigen::VectorXd::Zero(2);
  const Eigen::Index n = rnfc_.num_rules();
  const double g[2][2] = {{j.force_n_per_pct[0] * 100.0 / force_scale_n_, j.force_n_per_pct[1] * 100.0 / force_scale_n_},
                          {j.power_w_per_pct[0] * 100.0 / power_scale_w_, j.power_w_per_pct[1] * 100.0 / power_scale_w_}};
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index k = 0; k < 2; ++k) p.weights(n + k * (n + 1) + n, i) = g[i][k];
  }
  rnfc_.set_parameters(p);
  x_.setZero();
  reference_.setZero();
  u_.setZero();
}

void RobustCoupledController::reset(double feed_pct, double spindle_pct) noexcept {
  feed_pct_ = std::isfinite(feed_pct) ? feed_pct : 100.0;
  spindle_pct_ = std::isfinite(spindle_pct) ? spindle_pct : 100.0;
  since_entry_s_ = 0.0;
}

CoupledOutput RobustCoupledController::step(const CoupledInput& in) noexcept {
  // Own integrator, re-based on what the CNC applied when they part by more
  // than the tolerance (clamps, slew limit), so sub-1 % steps still add up.
  if (std::abs(feed_pct_ - in.applied_feed_pct) > windup_tolerance_pct_) feed_pct_ = in.applied_feed_pct;
  if (std::abs(spindle_pct_ - in.applied_spindle_pct) > windup_tolerance_pct_) spindle_pct_ = in.applied_spindle_pct;
  x_ << in.force_n / force_scale_n_, in.power_w / power_scale_w_;
  reference_ << in.force_ref_n / force_scale_n_, in.force_ref_rate_n_per_s / force_scale_n_,
      in.power_ref_w / power_scale_w_, in.power_ref_rate_w_per_s / power_scale_w_;
  const bool adapt = adaptive_ && since_entry_s_ >= adapt_delay_s_;
  if (std::isfinite(in.dt_s)) since_entry_s_ += in.dt_s;
  const core::RobustNfcStepResult r = rnfc_.step(x_, reference_, in.dt_s, adapt, u_);
  CoupledOutput out;
  out.flags = r.flags;
  if (std::isfinite(u_(0)) && std::isfinite(u_(1)) && std::isfinite(in.dt_s)) {
    feed_pct_ = std::clamp(feed_pct_ + 100.0 * u_(0) * in.dt_s, loop_.feed_min_pct, loop_.feed_max_pct);
    spindle_pct_ = std::clamp(spindle_pct_ + 100.0 * u_(1) * in.dt_s, loop_.spindle_min_pct, loop_.spindle_max_pct);
  }
  out.feed_pct = feed_pct_;
  out.spindle_pct = spindle_pct_;
  return out;
}

}  // namespace cncfnn::sim
