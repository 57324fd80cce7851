#pragma once
// Two-link robot arm of Lin, Tsai and Liu (2001), eqs. (47)-(49): the plant on
// which the robust neuro-fuzzy controller is compared with the gradient law.
// State x = [q1, q1dot, q2, q2dot] (rad, rad/s), input u = joint torques (N m).
// docs/lin-tsai-liu.md explains the two corrections to the printed model
// (Coriolis terms and the gravity cosine), both needed for energy conservation.

#include <Eigen/Dense>

namespace cncfnn::sim {

using RobotState = Eigen::Vector4d;   ///< [q1_rad, q1dot_rad_per_s, q2_rad, q2dot_rad_per_s]
using RobotInput = Eigen::Vector2d;   ///< joint torques, N m

/// Link parameters of eq. (47); defaults are the paper's true arm.
struct TwoLinkRobotParams {
  double l1_m = 2.04;
  double l2_m = 1.66;
  double j1_kg_m2 = 4.5;
  double j2_kg_m2 = 4.5;
  double m1_kg = 0.60;
  double m2_kg = 7.02;
  double gravity_m_per_s2 = 9.81;
  bool friction_and_disturbance = true;  ///< eq. (48) on or off
};

/// The paper's nominal ("rough model") parameters of Section 5.1.
[[nodiscard]] TwoLinkRobotParams nominal_robot_params() noexcept;

/// How the velocity-product terms of eq. (47) are formed.
enum class CoriolisForm {
  kChristoffel,  ///< derived from the inertia matrix: conserves energy (used everywhere)
  kAsPrinted,    ///< [-b s2 q1d (q1d + q2d); b s2 q2d^2] as printed; kept to show it does not
};

class TwoLinkRobot {
 public:
  explicit TwoLinkRobot(TwoLinkRobotParams params = {},
                        CoriolisForm coriolis = CoriolisForm::kChristoffel) noexcept;

  [[nodiscard]] const TwoLinkRobotParams& params() const noexcept { return params_; }

  /// Inertia matrix M(q2) of eq. (47).
  [[nodiscard]] Eigen::Matrix2d inertia(const RobotState& x) const noexcept;
  /// Velocity-product plus gravity torques h(x) (left-hand side minus M qdd).
  [[nodiscard]] Eigen::Vector2d bias_torque(const RobotState& x) const noexcept;
  /// Friction and external torque d(x, t) of eq. (48) (zero if switched off).
  [[nodiscard]] Eigen::Vector2d disturbance_torque(const RobotState& x, double t_s) const noexcept;
  /// Plant in the form (1): qdd = f(x) + G(x) u + M^-1 d; f = -M^-1 h, G = M^-1.
  [[nodiscard]] Eigen::Vector2d drift(const RobotState& x) const noexcept;
  [[nodiscard]] Eigen::Matrix2d input_gain(const RobotState& x) const noexcept;

  /// dx/dt for torque u at time t.
  [[nodiscard]] RobotState derivative(const RobotState& x, const RobotInput& u,
                                      double t_s) const noexcept;
  /// One classical Runge-Kutta step of length dt with u held constant (zero-order hold).
  [[nodiscard]] RobotState rk4_step(const RobotState& x, const RobotInput& u, double t_s,
                                    double dt_s) const noexcept;

  /// Kinetic plus potential energy, J; constant along solutions with u = 0
  /// and eq. (48) switched off.
  [[nodiscard]] double energy_j(const RobotState& x) const noexcept;

 private:
  TwoLinkRobotParams params_;
  CoriolisForm coriolis_;
};

/// Desired joint trajectory of eq. (49) with its first two derivatives, laid
/// out as the controller's reference: [q1d, q1d', q1d'', q2d, q2d', q2d''].
[[nodiscard]] Eigen::Matrix<double, 6, 1> robot_reference(double t_s) noexcept;

/// The paper's initial state (1.5, 0, -1.2, 0) in this state order.
[[nodiscard]] RobotState robot_initial_state() noexcept;

}  // namespace cncfnn::sim
