// The SN phase as recursive least squares: equal to the batch solution, why the
// paper's literal eq. (36) cannot be used, and the wind-up guard.
#include "core/recursive_least_squares.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace cncfnn::core {
namespace {

TEST(RecursiveLeastSquares, EqualsTheBatchRegularisedSolutionWithoutForgetting) {
  const int n = 12, samples = 200;
  const double q0 = 1e6;
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd truth = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
  Eigen::VectorXd theta0 = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
  Eigen::MatrixXd phis(samples, n);
  Eigen::VectorXd ys(samples);
  RecursiveLeastSquares rls(n, q0);
  Eigen::VectorXd theta = theta0, delta(n);
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd phi = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
    const double y = phi.dot(truth) + 0.1 * g(rng);
    phis.row(k) = phi.transpose();
    ys(k) = y;
    rls.update(phi, y - phi.dot(theta), 1.0, 1e300, delta);
    theta += delta;
  }
  // argmin sum (y - phi' th)^2 + (th - th0)' Q0^-1 (th - th0)
  const Eigen::MatrixXd a = phis.transpose() * phis + Eigen::MatrixXd::Identity(n, n) / q0;
  const Eigen::VectorXd b = phis.transpose() * ys + theta0 / q0;
  const Eigen::VectorXd batch = a.ldlt().solve(b);
  EXPECT_LT((theta - batch).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((rls.covariance() - a.inverse()).cwiseAbs().maxCoeff(), 1e-9);
  Eigen::MatrixXd copied(n, n);
  rls.copy_covariance(copied);
  EXPECT_EQ(copied, rls.covariance());
  EXPECT_EQ(copied, copied.transpose());
}

TEST(RecursiveLeastSquares, PapersLiteralEquation36LosesRankAndStopsLearning) {
  // Eq. (36): Q_r = Q - [P'QP]^-1 QPP'Q, without "lambda +" and without wf^2.
  const int s = 6;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd q = Eigen::MatrixXd::Identity(s, s);
  for (int k = 0; k < s; ++k) {
    Eigen::VectorXd p = Eigen::VectorXd::NullaryExpr(s, [&] { return u(rng); });
    p /= p.sum();
    const Eigen::VectorXd qp = q * p;
    q -= qp * qp.transpose() / p.dot(qp);
    EXPECT_LT((q * p).norm(), 1e-12) << "Q P_r = 0 after step " << k;
    if (k + 1 < s) {  // at the last step Q is zero up to rounding: checked by its norm below
      Eigen::FullPivLU<Eigen::MatrixXd> lu(q);
      lu.setThreshold(1e-9);
      EXPECT_EQ(lu.rank(), s - k - 1);
    }
  }
  EXPECT_LT(q.norm(), 1e-9);  // after S steps the gain wf Q P is zero for any P
  // The corrected update keeps full rank.
  RecursiveLeastSquares rls(s, 1.0);
  Eigen::VectorXd delta(s);
  for (int k = 0; k < 3 * s; ++k) {
    Eigen::VectorXd p = Eigen::VectorXd::NullaryExpr(s, [&] { return u(rng); });
    p /= p.sum();
    rls.update(p, 1.0, 1.0, 1e300, delta);
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(rls.covariance());
  EXPECT_EQ(lu.rank(), s);
  EXPECT_GT(delta.norm(), 0.0);
}

TEST(RecursiveLeastSquares, WindUpGuardBoundsTheCovarianceUnderAConstantRegressor) {
  const int s = 8;
  const double max_trace = 50.0;
  RecursiveLeastSquares guarded(s, 1.0), unguarded(s, 1.0);
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(s), delta(s);
  phi(2) = 1.0;  // steady cutting: the same rule fires every step
  bool suspended = false;
  for (int k = 0; k < 2000; ++k) {
    suspended |= (guarded.update(phi, 0.01, 0.98, max_trace, delta) & kRlsFlagForgettingSuspended) != 0;
    unguarded.update(phi, 0.01, 0.98, 1e300, delta);
  }
  EXPECT_TRUE(suspended);
  EXPECT_LE(guarded.covariance().trace(), max_trace);
  EXPECT_GT(unguarded.covariance().trace(), 1e10);  // what the guard prevents
}

TEST(RecursiveLeastSquares, ForgettingTracksAChangedPlant) {
  const int n = 3;
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d a(1, 2, 3), b(-1, 0.5, 2);
  RecursiveLeastSquares rls(n, 100.0);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(n), delta(n);
  for (int k = 0; k < 600; ++k) {
    Eigen::VectorXd phi = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
    const Eigen::Vector3d& truth = k < 300 ? a : b;
    rls.update(phi, phi.dot(truth) - phi.dot(theta), 0.95, 1e6, delta);
    theta += delta;
  }
  EXPECT_LT((theta - b).norm(), 1e-6);
}

TEST(RecursiveLeastSquares, NonFiniteErrorResetsInsteadOfPoisoningQ) {
  RecursiveLeastSquares rls(4, 2.0);
  Eigen::VectorXd phi = Eigen::VectorXd::Ones(4), delta(4);
  EXPECT_TRUE(rls.update(phi, std::numeric_limits<double>::quiet_NaN(), 1.0, 1e9, delta) & kRlsFlagReset);
  EXPECT_TRUE(rls.covariance().allFinite());
  EXPECT_EQ(delta.norm(), 0.0);
}

}  // namespace
}  // namespace cncfnn::core
