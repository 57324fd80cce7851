#include "core/riccati_lyapunov.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

bool is_spd(const Eigen::MatrixXd& p) {
  return p.isApprox(p.transpose(), 1e-12) && Eigen::LLT<Eigen::MatrixXd>(p).info() == Eigen::Success;
}

bool is_hurwitz(const Eigen::MatrixXd& a) {
  return (a.eigenvalues().real().array() < 0.0).all();
}

TEST(ErrorDynamicsMatrix, IsTheCompanionMatrixOfEq22) {
  const Eigen::MatrixXd a = error_dynamics_matrix(Eigen::Vector3d(6.0, 11.0, 6.0));
  Eigen::Matrix3d expected;
  expected << 0, 1, 0, 0, 0, 1, -6, -11, -6;
  EXPECT_TRUE(a.isApprox(expected));
  // (s+1)(s+2)(s+3): eigenvalues -1, -2, -3.
  Eigen::VectorXd ev = a.eigenvalues().real();
  std::sort(ev.data(), ev.data() + ev.size());
  EXPECT_NEAR(ev(0), -3.0, 1e-9);
  EXPECT_NEAR(ev(2), -1.0, 1e-9);
}

TEST(Lyapunov, ResidualIsRoundOffForTheRobotErrorDynamics) {
  const Eigen::MatrixXd a = error_dynamics_matrix(Eigen::Vector2d(2000.0, 405.0));
  const Eigen::MatrixXd q = 10.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd p = solve_continuous_lyapunov(a, q);
  EXPECT_LT(lyapunov_residual(a, p, q), 1e-10);
  EXPECT_TRUE(is_spd(p));
  // Closed form for r = 2: P12 = q11 / (2 alpha1).
  EXPECT_NEAR(p(0, 1), 10.0 / 4000.0, 1e-14);
}

TEST(Lyapunov, ResidualIsRoundOffForARandomStableMatrix) {
  std::srand(7);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(5, 5);
  a.diagonal().array() -= 4.0;  // Gershgorin: every eigenvalue in Re < 0
  ASSERT_TRUE(is_hurwitz(a));
  const Eigen::MatrixXd b = Eigen::MatrixXd::Random(5, 5);
  const Eigen::MatrixXd q = b * b.transpose() + Eigen::MatrixXd::Identity(5, 5);
  const Eigen::MatrixXd p = solve_continuous_lyapunov(a, q);
  EXPECT_LT(lyapunov_residual(a, p, q), 1e-11 * q.norm());
  EXPECT_TRUE(is_spd(p));
}

TEST(Lyapunov, SingularEquationThrowsInsteadOfReturningGarbage) {
  Eigen::MatrixXd a(2, 2);
  a << 0, 1, -1, 0;  // eigenvalues +-i: lambda_1 + lambda_2 = 0
  try {
    (void)solve_continuous_lyapunov(a, Eigen::MatrixXd::Identity(2, 2));
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
}

TEST(Lyapunov, RejectsMismatchedAndNonFiniteInput) {
  EXPECT_THROW((void)solve_continuous_lyapunov(Eigen::MatrixXd::Identity(2, 3), Eigen::MatrixXd::Identity(2, 2)),
               std::invalid_argument);
  Eigen::MatrixXd q = Eigen::MatrixXd::Identity(2, 2);
  q(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)solve_continuous_lyapunov(-Eigen::MatrixXd::Identity(2, 2), q), std::invalid_argument);
}

TEST(Riccati, ScalarLqrCaseMatchesTheClosedForm) {
  // 2 a x - x^2 + q = 0 with a = 1, q = 1: x = 1 + sqrt(2) (a - x < 0).
  const Eigen::MatrixXd x = solve_continuous_riccati(Eigen::MatrixXd::Constant(1, 1, 1.0),
                                                     Eigen::MatrixXd::Constant(1, 1, -1.0),
                                                     Eigen::MatrixXd::Constant(1, 1, 1.0));
  EXPECT_NEAR(x(0, 0), 1.0 + std::sqrt(2.0), 1e-12);
}

TEST(Riccati, Eq25ResidualIsRoundOffAndSolutionStabilises) {
  // P A + A^T P + P b b^T P / rho^2 + Q = 0 with the robot's design values.
  const Eigen::MatrixXd a = error_dynamics_matrix(Eigen::Vector2d(2000.0, 405.0));
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(2, 2);
  s(1, 1) = 1.0 / (0.01 * 0.01);
  const Eigen::MatrixXd q = 10.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd p = solve_continuous_riccati(a, s, q);
  EXPECT_LT(riccati_residual(a, s, q, p), 1e-9 * (1.0 + p.norm() * p.norm() * s.norm()));
  EXPECT_TRUE(is_spd(p));
  EXPECT_TRUE(is_hurwitz(a + s * p));
}

TEST(Riccati, Eq25WithRhoBelowTheAttenuationLevelReportsNoSolution) {
  // |Q^1/2 (sI - A)^-1 b|_inf is about 0.33 for alpha = (25, 10): rho = 0.01 is infeasible.
  const Eigen::MatrixXd a = error_dynamics_matrix(Eigen::Vector2d(25.0, 10.0));
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(2, 2);
  s(1, 1) = 1.0 / (0.01 * 0.01);
  try {
    (void)solve_continuous_riccati(a, s, 10.0 * Eigen::MatrixXd::Identity(2, 2));
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no stabilising solution"), std::string::npos) << e.what();
  }
  // rho = 0.4 is above the level: a solution exists.
  s(1, 1) = 1.0 / (0.4 * 0.4);
  const Eigen::MatrixXd q = 10.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd p = solve_continuous_riccati(a, s, q);
  EXPECT_LT(riccati_residual(a, s, q, p), 1e-9 * (1.0 + p.norm() * p.norm() * s.norm()));
  EXPECT_TRUE(is_spd(p));
}

TEST(Riccati, ThirdOrderH2CaseResidual) {
  const Eigen::MatrixXd a = error_dynamics_matrix(Eigen::Vector3d(6.0, 11.0, 6.0));
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(3, 3);
  s(2, 2) = -2.0;  // LQR-type sign
  const Eigen::MatrixXd q = Eigen::Vector3d(3.0, 2.0, 1.0).asDiagonal();
  const Eigen::MatrixXd p = solve_continuous_riccati(a, s, q);
  EXPECT_LT(riccati_residual(a, s, q, p), 1e-10);
  EXPECT_TRUE(is_spd(p));
  EXPECT_TRUE(is_hurwitz(a + s * p));
}

}  // namespace
}  // namespace cncfnn::core
