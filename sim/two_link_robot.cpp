#include "sim/two_link_robot.hpp"

#include <cmath>
#include <numbers>

namespace cncfnn::sim {

TwoLinkRobotParams nominal_robot_params() noexcept {
  TwoLinkRobotParams p;
  p.l1_m = 2.0;
  p.l2_m = 1.6;
  p.j1_kg_m2 = 4.8;
  p.j2_kg_m2 = 5.1;
  p.m1_kg = 0.48;
  p.m2_kg = 6.30;
  return p;
}

TwoLinkRobot::TwoLinkRobot(TwoLinkRobotParams params, CoriolisForm coriolis) noexcept
    : params_(params), coriolis_(coriolis) {}

Eigen::Matrix2d TwoLinkRobot::inertia(const RobotState& x) const noexcept {
  const double r1 = 0.5 * params_.l1_m;
  const double r2 = 0.5 * params_.l2_m;
  const double m1 = params_.m1_kg;
  const double m2 = params_.m2_kg;
  const double c2 = std::cos(x(2));
  Eigen::Matrix2d mm;
  mm(0, 0) = (m1 + m2) * r1 * r1 + m2 * r2 * r2 + 2.0 * m2 * r1 * r2 * c2 + params_.j1_kg_m2;
  mm(0, 1) = m2 * r2 * r2 + m2 * r1 * r2 * c2;
  mm(1, 0) = mm(0, 1);
  mm(1, 1) = m2 * r2 * r2 + params_.j2_kg_m2;
  return mm;
}

Eigen::Vector2d TwoLinkRobot::bias_torque(const RobotState& x) const noexcept {
  const double r1 = 0.5 * params_.l1_m;
  const double r2 = 0.5 * params_.l2_m;
  const double m1 = params_.m1_kg;
  const double m2 = params_.m2_kg;
  const double b = m2 * r1 * r2;
  const double s2 = std::sin(x(2));
  const double qd1 = x(1);
  const double qd2 = x(3);
  Eigen::Vector2d h;
  if (coriolis_ == CoriolisForm::kChristoffel) {
    h(0) = -b * s2 * (2.0 * qd1 * qd2 + qd2 * qd2);
    h(1) = b * s2 * qd1 * qd1;
  } else {
    h(0) = -b * s2 * qd1 * (qd1 + qd2);
    h(1) = b * s2 * qd2 * qd2;
  }
  // Gravity from the potential U = g ((m1 + m2) l1 sin q1 + m2 l2 sin(q1 + q2)):
  // the paper's lengths, with cos q1 where the print has cos q2.
  const double g = params_.gravity_m_per_s2;
  const double c1 = std::cos(x(0));
  const double c12 = std::cos(x(0) + x(2));
  h(0) += ((m1 + m2) * params_.l1_m * c1 + m2 * params_.l2_m * c12) * g;
  h(1) += m2 * params_.l2_m * c12 * g;
  return h;
}

Eigen::Vector2d TwoLinkRobot::disturbance_torque(const RobotState& x, double t_s) const noexcept {
  if (!params_.friction_and_disturbance) {
    return Eigen::Vector2d::Zero();
  }
  const double s1 = std::sin(x(1));
  const double s2 = std::sin(x(3));
  const double st = std::sin(t_s);
  return {2.0 * s1 + 2.5 * s2 + 0.5 * st, 5.0 * s1 + 4.0 * s2 + 0.4 * st};
}

Eigen::Vector2d TwoLinkRobot::drift(const RobotState& x) const noexcept {
  return -inertia(x).ldlt().solve(bias_torque(x));
}

Eigen::Matrix2d TwoLinkRobot::input_gain(const RobotState& x) const noexcept {
  return inertia(x).inverse();
}

RobotState TwoLinkRobot::derivative(const RobotState& x, const RobotInput& u,
                                    double t_s) const noexcept {
  const Eigen::Vector2d qdd =
      inertia(x).ldlt().solve(u + disturbance_torque(x, t_s) - bias_torque(x));
  return {x(1), qdd(0), x(3), qdd(1)};
}

RobotState TwoLinkRobot::rk4_step(const RobotState& x, const RobotInput& u, double t_s,
                                  double dt_s) const noexcept {
  const RobotState k1 = derivative(x, u, t_s);
  const RobotState k2 = derivative(x + 0.5 * dt_s * k1, u, t_s + 0.5 * dt_s);
  const RobotState k3 = derivative(x + 0.5 * dt_s * k2, u, t_s + 0.5 * dt_s);
  const RobotState k4 = derivative(x + dt_s * k3, u, t_s + dt_s);
  return x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

double TwoLinkRobot::energy_j(const RobotState& x) const noexcept {
  const Eigen::Vector2d qd(x(1), x(3));
  const double kinetic = 0.5 * qd.dot(inertia(x) * qd);
  const double g = params_.gravity_m_per_s2;
  const double potential = g * ((params_.m1_kg + params_.m2_kg) * params_.l1_m * std::sin(x(0)) +
                                params_.m2_kg * params_.l2_m * std::sin(x(0) + x(2)));
  return kinetic + potential;
}

Eigen::Matrix<double, 6, 1> robot_reference(double t_s) noexcept {
  constexpr double kPi = std::numbers::pi;
  constexpr double kW = 0.5 * kPi;  // rad/s
  constexpr double kA1 = kPi / 12.0;
  // Eq. (49) as printed: both q2d terms are cos(0.5 pi t), so they add up.
  constexpr double kA2 = 2.5 * kPi / 12.0 + 2.5 * kPi / 24.0;
  const double s = std::sin(kW * t_s);
  const double c = std::cos(kW * t_s);
  Eigen::Matrix<double, 6, 1> r;
  r << kA1 * s, kA1 * kW * c, -kA1 * kW * kW * s, kA2 * c, -kA2 * kW * s, -kA2 * kW * kW * c;
  return r;
}

RobotState robot_initial_state() noexcept { return {1.5, 0.0, -1.2, 0.0}; }

}  // namespace cncfnn::sim
