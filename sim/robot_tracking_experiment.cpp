#include "sim/robot_tracking_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "core/feed_controller.hpp"

namespace cncfnn::sim {
namespace {

constexpr double kReferencePeriodS = 4.0;  // eq. (49): 0.5 pi rad/s
constexpr int kTrainingPoints = 32;

}  // namespace

core::RobustNfcConfig make_robot_controller_config(const RobotExperimentConfig& cfg) {
  core::RobustNfcConfig c;
  c.relative_degree = Eigen::Vector2i(2, 2);
  // NB, ZE, PB: exp(-4 (x -+ 1.8)^2) = exp(-(x - m)^2 / 0.25).
  core::make_grid_rules(Eigen::Vector3d(-1.8, 0.0, 1.8), 0.25, 4, c.rule_centres, c.rule_curvatures);
  c.alpha = {cfg.alpha, cfg.alpha};
  c.law = cfg.law;
  c.q = {cfg.q_diag * Eigen::Matrix2d::Identity(), cfg.q_diag * Eigen::Matrix2d::Identity()};
  c.rho = cfg.rho;
  // R_1 = diag[0.01 I, 32000 I, 20000 I], R_2 = diag[0.025 I, 20000 I, 3200 I].
  c.theta_rate = Eigen::Vector2d(1.0 / 0.01, 1.0 / 0.025);
  c.omega_rate.resize(2, 2);
  c.omega_rate << 1.0 / 32000.0, 1.0 / 20000.0, 1.0 / 20000.0, 1.0 / 3200.0;
  c.vartheta_rate = Eigen::Vector2d::Constant(1.0 / cfg.r_vartheta);
  c.sigma_theta = cfg.sigma;
  c.sigma_vartheta = cfg.sigma;
  c.tanh_width = cfg.tanh_width;
  c.dead_zone = cfg.dead_zone;
  c.theta_max = cfg.theta_max;
  c.omega_max = cfg.omega_max;
  c.vartheta_max = cfg.vartheta_max;
  c.boundary_layer = cfg.boundary_layer;
  c.input_limit = Eigen::Vector2d::Constant(cfg.torque_limit_n_m);
  c.fixed_ts_credit = cfg.fixed_ts_credit;
  return c;
}

core::RobustNfcParameters make_robot_initial_parameters(
    const RobotExperimentConfig& cfg, const core::RobustNeuroFuzzyController& controller,
    RobotExperimentResult* result) {
  const Eigen::Index rules = controller.num_rules();
  if (cfg.init == RobotInitialisation::kRandom) {
    std::mt19937_64 rng(cfg.seed);
    std::uniform_real_distribution<double> theta_dist(-10.0, 10.0);
    std::uniform_real_distribution<double> omega_dist(-2.0, 2.0);
    core::RobustNfcParameters p;
    p.weights.resize(controller.num_weights(), 2);
    for (Eigen::Index i = 0; i < 2; ++i) {
      for (Eigen::Index k = 0; k < controller.num_weights(); ++k) {
        p.weights(k, i) = k < rules ? theta_dist(rng) : omega_dist(rng);
      }
    }
    p.vartheta = Eigen::Vector2d::Zero();
    return p;
  }
  // Nominal "rough model" without friction or disturbance, sampled on one
  // period of the desired trajectory.
  TwoLinkRobotParams nominal = nominal_robot_params();
  nominal.friction_and_disturbance = false;
  const TwoLinkRobot model(nominal);
  std::vector<Eigen::VectorXd> xs;
  std::vector<Eigen::VectorXd> fs;
  std::vector<Eigen::MatrixXd> gs;
  for (int k = 0; k < kTrainingPoints; ++k) {
    const auto r = robot_reference(kReferencePeriodS * k / kTrainingPoints);
    const RobotState x(r(0), r(1), r(3), r(4));
    xs.emplace_back(x);
    fs.emplace_back(model.drift(x));
    gs.emplace_back(model.input_gain(x));
  }
  core::RobustNfcParameters p = core::fit_parameters_least_squares(controller, xs, fs, gs, cfg.fit_ridge);
  if (result != nullptr) {
    // Fit quality on the training points, with a scratch copy of the controller.
    core::RobustNeuroFuzzyController probe(controller.config());
    probe.set_parameters(p);
    double ef = 0.0;
    double eg = 0.0;
    Eigen::VectorXd f_hat(2);
    Eigen::MatrixXd g_hat(2, 2);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      probe.estimate_model(xs[k], f_hat, g_hat);
      ef += (f_hat - fs[k]).squaredNorm();
      eg += (g_hat - gs[k]).squaredNorm();
    }
    result->fit_rms_f = std::sqrt(ef / (2.0 * xs.size()));
    result->fit_rms_g = std::sqrt(eg / (4.0 * xs.size()));
  }
  return p;
}

RobotExperimentResult run_robot_experiment(const RobotExperimentConfig& cfg) {
  if (!(cfg.dt_s > 0.0) || !(cfg.duration_s > 0.0) || cfg.rk4_substeps < 1) {
    throw std::invalid_argument("run_robot_experiment: dt_s and duration_s must be > 0, rk4_substeps >= 1");
  }
  RobotExperimentResult result;
  core::RobustNeuroFuzzyController controller(make_robot_controller_config(cfg));
  controller.set_parameters(make_robot_initial_parameters(cfg, controller, &result));
  const Eigen::Index rules = controller.num_rules();
  auto theta_norm = [&](Eigen::Index i) { return controller.parameters().weights.col(i).head(rules).norm(); };
  auto omega_norm = [&](Eigen::Index i) { return controller.parameters().weights.col(i).tail(2 * (rules + 1)).norm(); };
  result.initial_theta_norm = std::max(theta_norm(0), theta_norm(1));
  result.initial_omega_norm = std::max(omega_norm(0), omega_norm(1));

  const TwoLinkRobot arm{TwoLinkRobotParams{}};
  RobotState x = robot_initial_state();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  const auto steps = static_cast<std::int64_t>(std::llround(cfg.duration_s / cfg.dt_s));
  const auto record_every = std::max<std::int64_t>(1, std::llround(cfg.record_every_s / cfg.dt_s));
  const double h = cfg.dt_s / cfg.rk4_substeps;
  const double residual_start = cfg.duration_s - kReferencePeriodS;
  Eigen::Vector2d sum_sq = Eigen::Vector2d::Zero();
  Eigen::Vector2d residual_sq = Eigen::Vector2d::Zero();
  Eigen::Vector2d tanh_arg_sq = Eigen::Vector2d::Zero();
  double f_lr_sum = 0.0;
  std::int64_t residual_n = 0;
  for (std::int64_t k = 0; k <= steps; ++k) {
    const double t = k * cfg.dt_s;
    const auto ref = robot_reference(t);
    const Eigen::VectorXd xv = x;
    const auto step = controller.step(xv, ref, cfg.dt_s, true, u);
    const Eigen::Vector2d e(x(0) - ref(0), x(2) - ref(3));
    sum_sq += e.cwiseAbs2();
    if (t >= residual_start - 1e-12) {
      residual_sq += e.cwiseAbs2();
      tanh_arg_sq += (controller.weighted_error() * step.spread_basis_sum / cfg.tanh_width).cwiseAbs2();
      f_lr_sum += step.spread_basis_sum;
      result.residual_max_rad = result.residual_max_rad.cwiseMax(e.cwiseAbs());
      ++residual_n;
    }
    result.max_abs_torque_n_m = std::max(result.max_abs_torque_n_m, u.cwiseAbs().maxCoeff());
    result.max_abs_state = std::max(result.max_abs_state, x.cwiseAbs().maxCoeff());
    result.max_theta_norm = std::max({result.max_theta_norm, theta_norm(0), theta_norm(1)});
    result.max_omega_norm = std::max({result.max_omega_norm, omega_norm(0), omega_norm(1)});
    result.max_abs_vartheta = std::max(result.max_abs_vartheta, controller.parameters().vartheta.cwiseAbs().maxCoeff());
    result.regularised_steps += (step.flags & core::kRobustNfcFlagRegularised) != 0;
    result.saturated_steps += (step.flags & core::kRobustNfcFlagSaturated) != 0;
    result.rejected_updates += (step.flags & core::kControllerFlagUpdateRejected) != 0;
    result.dead_zone_steps += (step.flags & core::kRobustNfcFlagDeadZone) != 0;
    if (k % record_every == 0) {
      RobotSample s;
      s.t_s = t;
      s.x = x;
      s.q_desired_rad = Eigen::Vector2d(ref(0), ref(3));
      s.u_n_m = u;
      s.a_lr = controller.spread_difference();
      s.vartheta = controller.parameters().vartheta;
      s.theta_norm = Eigen::Vector2d(theta_norm(0), theta_norm(1));
      s.omega_norm = Eigen::Vector2d(omega_norm(0), omega_norm(1));
      result.samples.push_back(s);
    }
    if (!x.allFinite() || !u.allFinite()) {
      result.finite = false;
      break;
    }
    if (k == steps) {
      break;
    }
    for (int sub = 0; sub < cfg.rk4_substeps; ++sub) {
      x = arm.rk4_step(x, Eigen::Vector2d(u(0), u(1)), t + sub * h, h);
    }
    ++result.steps;
  }
  result.finite = result.finite && controller.parameters().weights.allFinite();
  const double n = static_cast<double>(result.steps + 1);
  result.rms_error_rad = (sum_sq / n).cwiseSqrt();
  if (residual_n > 0) {
    result.residual_rms_rad = (residual_sq / static_cast<double>(residual_n)).cwiseSqrt();
    result.residual_tanh_arg_rms = (tanh_arg_sq / static_cast<double>(residual_n)).cwiseSqrt();
    result.residual_spread_basis_mean = f_lr_sum / static_cast<double>(residual_n);
  }
  return result;
}

}  // namespace cncfnn::sim
