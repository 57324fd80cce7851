#pragma once
// The robot comparison of Lin, Tsai and Liu (2001), Section 5: the robust
// neuro-fuzzy controller (gradient or robust law, nominal-model or random
// initial parameters) tracking eq. (49) on the two-link arm. Shared by the
// cncfnn-robot tool (60 s runs, figures) and the tests (short smoke runs).

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "core/robust_neuro_fuzzy_controller.hpp"
#include "sim/two_link_robot.hpp"

namespace cncfnn::sim {

enum class RobotInitialisation : std::uint8_t {
  kNominalModel = 0,  ///< least squares on 32 points of the desired trajectory, nominal arm
  kRandom = 1,        ///< theta in (-10, 10), omega in (-2, 2), fixed seed
};

/// One experiment. Defaults are the paper's design values where it gives
/// them and the choices of docs/lin-tsai-liu.md where it does not.
struct RobotExperimentConfig {
  core::RobustAdaptationLaw law = core::RobustAdaptationLaw::kRobust;
  RobotInitialisation init = RobotInitialisation::kNominalModel;
  double duration_s = 60.0;
  double dt_s = 1e-3;             ///< controller period = zero-order-hold interval
  int rk4_substeps = 1;           ///< RK4 steps of the arm per controller period
  Eigen::Vector2d alpha{2000.0, 405.0};  ///< c' = qdd_d - alpha1 e - alpha2 edot; poles -5, -400
  double rho = 0.01;
  double q_diag = 10.0;           ///< Q_i = Q'_i = 10 I
  double dead_zone = 1e-5;        ///< d0 on sqrt(sum (b^T P e)^2)
  double sigma = 0.002;           ///< sigma_1 = sigma_2
  double tanh_width = 0.005;      ///< epsilon
  double r_vartheta = 0.025;
  double theta_max = 1e4;
  double omega_max = 1e2;
  double vartheta_max = 1e3;
  double boundary_layer = 1.0;
  double fit_ridge = 1e-3;
  bool fixed_ts_credit = false;   ///< omega_ii^(N+1) = 1 as eq. (8) reads (see RobustNfcConfig)
  std::uint64_t seed = 2001;
  double record_every_s = 0.01;  ///< sampling of the recorded time series
  double torque_limit_n_m = 2000.0;  ///< the paper states none; about 7x the largest gravity torque
};

/// One recorded sample.
struct RobotSample {
  double t_s = 0.0;
  RobotState x = RobotState::Zero();
  Eigen::Vector2d q_desired_rad = Eigen::Vector2d::Zero();
  Eigen::Vector2d u_n_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d a_lr = Eigen::Vector2d::Zero();
  Eigen::Vector2d vartheta = Eigen::Vector2d::Zero();
  Eigen::Vector2d theta_norm = Eigen::Vector2d::Zero();  ///< |theta_i| block (the N rule weights)
  Eigen::Vector2d omega_norm = Eigen::Vector2d::Zero();  ///< |[omega_i1; omega_i2]|
};

struct RobotExperimentResult {
  std::vector<RobotSample> samples;
  Eigen::Vector2d rms_error_rad = Eigen::Vector2d::Zero();       ///< whole run
  Eigen::Vector2d residual_rms_rad = Eigen::Vector2d::Zero();    ///< last reference period (4 s)
  Eigen::Vector2d residual_max_rad = Eigen::Vector2d::Zero();    ///< max |e| in the last period
  Eigen::Vector2d residual_tanh_arg_rms = Eigen::Vector2d::Zero();  ///< b^T P e f_LR / eps, last period
  double residual_spread_basis_mean = 0.0;  ///< f_LR, last period
  double max_abs_torque_n_m = 0.0;
  double max_abs_state = 0.0;
  double max_theta_norm = 0.0;
  double max_omega_norm = 0.0;
  double max_abs_vartheta = 0.0;
  double initial_theta_norm = 0.0;
  double initial_omega_norm = 0.0;
  double fit_rms_f = 0.0;  ///< nominal fit: RMS of f^0 - f^ on the training points (0 for random)
  double fit_rms_g = 0.0;
  std::int64_t steps = 0;
  std::int64_t regularised_steps = 0;
  std::int64_t saturated_steps = 0;
  std::int64_t rejected_updates = 0;
  std::int64_t dead_zone_steps = 0;
  bool finite = true;  ///< every state, input and parameter stayed finite
};

/// Controller configuration of the paper's robot (81 rules {NB, ZE, PB} on the four states).
[[nodiscard]] core::RobustNfcConfig make_robot_controller_config(const RobotExperimentConfig& cfg);

/// Initial parameters for the chosen initialisation (fit or random); fills the
/// fit residuals of `result` when fitting.
[[nodiscard]] core::RobustNfcParameters make_robot_initial_parameters(
    const RobotExperimentConfig& cfg, const core::RobustNeuroFuzzyController& controller,
    RobotExperimentResult* result);

/// Runs one experiment on the true arm (paper's parameters, eq. 48 on).
[[nodiscard]] RobotExperimentResult run_robot_experiment(const RobotExperimentConfig& cfg);

}  // namespace cncfnn::sim
