#include "sim/two_link_robot.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cncfnn::sim {
namespace {

TwoLinkRobotParams conservative() {
  TwoLinkRobotParams p;
  p.friction_and_disturbance = false;
  return p;
}

RobotState simulate(const TwoLinkRobot& arm, RobotState x, double duration_s, double dt_s,
                    bool torque) {
  const auto steps = static_cast<int>(std::llround(duration_s / dt_s));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt_s;
    // A smooth torque profile, held over each step (as the controller's ZOH):
    // evaluated at the step start so every dt integrates the same piecewise
    // signal only in the limit; use a torque that is constant per 0.1 s slot.
    const double slot = std::floor(t / 0.1 + 1e-9);
    const RobotInput u = torque ? RobotInput(40.0 * std::sin(slot), -25.0 * std::cos(0.7 * slot))
                                : RobotInput::Zero();
    x = arm.rk4_step(x, u, t, dt_s);
  }
  return x;
}

TEST(TwoLinkRobot, EnergyIsConservedWithoutInputOrFriction) {
  const TwoLinkRobot arm(conservative());
  RobotState x = robot_initial_state();
  const double e0 = arm.energy_j(x);
  double worst = 0.0;
  double speed = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 ms: the arm swings through large angles
    x = arm.rk4_step(x, RobotInput::Zero(), k * 1e-3, 1e-3);
    worst = std::max(worst, std::abs(arm.energy_j(x) - e0));
    speed = std::max(speed, std::abs(x(1)) + std::abs(x(3)));
  }
  const double scale = std::abs(e0) + 0.5 * arm.inertia(x).norm() * speed * speed;
  EXPECT_GT(speed, 1.0);  // it really moved
  EXPECT_LT(worst / scale, 1e-7) << "energy drift " << worst << " J of " << scale;
}

TEST(TwoLinkRobot, PrintedCoriolisTermsDoNotConserveEnergy) {
  // The velocity products as printed in eq. (47) are not those of the printed
  // inertia matrix: energy drifts by orders of magnitude more than round-off.
  const TwoLinkRobot printed(conservative(), CoriolisForm::kAsPrinted);
  RobotState x = robot_initial_state();
  const double e0 = printed.energy_j(x);
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    x = printed.rk4_step(x, RobotInput::Zero(), k * 1e-3, 1e-3);
    worst = std::max(worst, std::abs(printed.energy_j(x) - e0));
  }
  EXPECT_GT(worst / std::abs(e0), 1e-3);
}

TEST(TwoLinkRobot, Rk4IsFourthOrderAndStepIndependentAtOneMillisecond) {
  // Friction and disturbance on, piecewise-constant torque with slot edges on
  // every grid: the error of dt must shrink 16x per halving.
  const TwoLinkRobot arm{TwoLinkRobotParams{}};
  const RobotState x0 = robot_initial_state();
  const RobotState ref = simulate(arm, x0, 2.0, 1.25e-4, true);
  const double e4 = (simulate(arm, x0, 2.0, 4e-3, true) - ref).norm();
  const double e2 = (simulate(arm, x0, 2.0, 2e-3, true) - ref).norm();
  const double e1 = (simulate(arm, x0, 2.0, 1e-3, true) - ref).norm();
  EXPECT_GT(e4 / e2, 12.0);
  EXPECT_LT(e4 / e2, 20.0);
  EXPECT_GT(e2 / e1, 12.0);
  EXPECT_LT(e1, 1e-8) << "the 1 ms step used by the tool differs from the reference by " << e1;
}

TEST(TwoLinkRobot, DerivativeIsThePlantFormOfEq1) {
  // qdd = f(x) + G(x) u + M^-1 d with f = -M^-1 h, G = M^-1.
  const TwoLinkRobot arm{TwoLinkRobotParams{}};
  const RobotState x(0.3, -0.7, 1.1, 0.4);
  const RobotInput u(12.0, -3.0);
  const double t = 0.8;
  const RobotState dx = arm.derivative(x, u, t);
  const Eigen::Vector2d qdd = arm.drift(x) + arm.input_gain(x) * u +
                              arm.inertia(x).inverse() * arm.disturbance_torque(x, t);
  EXPECT_NEAR(dx(1), qdd(0), 1e-12);
  EXPECT_NEAR(dx(3), qdd(1), 1e-12);
  EXPECT_EQ(dx(0), x(1));
  EXPECT_EQ(dx(2), x(3));
}

TEST(TwoLinkRobot, InertiaIsSymmetricPositiveDefiniteWithThePapersValues) {
  const TwoLinkRobot arm{TwoLinkRobotParams{}};
  for (double q2 : {-3.0, -1.2, 0.0, 0.9, 3.1}) {
    const Eigen::Matrix2d m = arm.inertia(RobotState(0.0, 0.0, q2, 0.0));
    EXPECT_EQ(m(0, 1), m(1, 0));
    EXPECT_EQ(Eigen::LLT<Eigen::Matrix2d>(m).info(), Eigen::Success);
  }
  // q2 = 0: M11 = (m1 + m2) r1^2 + m2 r2^2 + 2 m2 r1 r2 + J1 with r = l / 2.
  const Eigen::Matrix2d m0 = arm.inertia(RobotState::Zero());
  EXPECT_NEAR(m0(0, 0), 7.62 * 1.02 * 1.02 + 7.02 * 0.83 * 0.83 + 2 * 7.02 * 1.02 * 0.83 + 4.5, 1e-12);
  EXPECT_NEAR(m0(1, 1), 7.02 * 0.83 * 0.83 + 4.5, 1e-12);
}

TEST(TwoLinkRobot, DisturbanceIsEq48) {
  const TwoLinkRobot arm{TwoLinkRobotParams{}};
  const RobotState x(0.0, 0.5, 0.0, -0.2);
  const Eigen::Vector2d d = arm.disturbance_torque(x, 1.3);
  EXPECT_NEAR(d(0), 2.0 * std::sin(0.5) + 2.5 * std::sin(-0.2) + 0.5 * std::sin(1.3), 1e-15);
  EXPECT_NEAR(d(1), 5.0 * std::sin(0.5) + 4.0 * std::sin(-0.2) + 0.4 * std::sin(1.3), 1e-15);
  EXPECT_EQ(TwoLinkRobot(conservative()).disturbance_torque(x, 1.3), Eigen::Vector2d::Zero());
}

TEST(TwoLinkRobot, ReferenceDerivativesMatchFiniteDifferences) {
  const double h = 1e-5;
  for (double t : {0.0, 0.7, 2.3, 5.1}) {
    const auto r = robot_reference(t);
    const auto rp = robot_reference(t + h);
    const auto rm = robot_reference(t - h);
    for (int joint = 0; joint < 2; ++joint) {
      const int o = 3 * joint;
      EXPECT_NEAR(r(o + 1), (rp(o) - rm(o)) / (2 * h), 1e-8);
      EXPECT_NEAR(r(o + 2), (rp(o + 1) - rm(o + 1)) / (2 * h), 1e-8);
    }
  }
  EXPECT_NEAR(robot_reference(0.0)(3), 2.5 * M_PI / 12 + 2.5 * M_PI / 24, 1e-15);
  EXPECT_EQ(robot_initial_state(), RobotState(1.5, 0.0, -1.2, 0.0));
}

}  // namespace
}  // namespace cncfnn::sim
