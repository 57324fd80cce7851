// The AVX2 loops of RecursiveLeastSquares give the estimates of Eigen's loops
// (same corrections, same flags, same covariance to rounding) for every size
// the masks and tails distinguish, with and without forgetting and wind-up guard.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "core/forward_kernel.hpp"
#include "core/recursive_least_squares.hpp"

namespace cncfnn::core {
namespace {

struct Worst {
  double delta = 0.0, covariance = 0.0;
  int flag_mismatches = 0, suspended = 0;
};

Worst run_both(int n, double forgetting, double max_trace, int steps) {
  RecursiveLeastSquares eigen(n, 100.0), fast(n, 100.0);
  eigen.set_use_avx2(false);
  fast.set_use_avx2(true);
  std::mt19937 rng(static_cast<unsigned>(n * 7 + steps));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd phi(n), de(n), df(n), theta = Eigen::VectorXd::Random(n);
  Worst w;
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) phi(i) = u(rng) * (i % 3 == 0 ? 1.0 : 0.1);  // uneven excitation
    const double e = phi.dot(theta) + 0.01 * u(rng);
    const auto fe = eigen.update(phi, e, forgetting, max_trace, de);
    const auto ff = fast.update(phi, e, forgetting, max_trace, df);
    if (fe != ff) ++w.flag_mismatches;
    if ((fe & kRlsFlagForgettingSuspended) != 0) ++w.suspended;
    w.delta = std::max(w.delta, (de - df).cwiseAbs().maxCoeff() / std::max(de.cwiseAbs().maxCoeff(), 1e-300));
  }
  const Eigen::MatrixXd qe = eigen.covariance(), qf = fast.covariance();
  w.covariance = (qe - qf).cwiseAbs().maxCoeff() / qe.cwiseAbs().maxCoeff();
  return w;
}

class RlsAvx2 : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cpu_has_avx2_fma()) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  }
};

TEST_F(RlsAvx2, MatchesEigensLoopsForEverySizeWithoutForgetting) {
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 13, 16, 49}) {
    const Worst w = run_both(n, 1.0, 1e12, 300);
    EXPECT_EQ(w.flag_mismatches, 0) << n;
    EXPECT_LE(w.delta, 1e-12) << n;
    EXPECT_LE(w.covariance, 1e-12) << n;
  }
}

TEST_F(RlsAvx2, MatchesEigensLoopsWithForgettingAndTheWindUpGuard) {
  for (int n : {3, 7, 49, 343}) {
    const Worst w = run_both(n, 0.95, 50.0 * n, n == 343 ? 60 : 400);
    EXPECT_EQ(w.flag_mismatches, 0) << n;
    EXPECT_LE(w.delta, 1e-12) << n;
    EXPECT_LE(w.covariance, 1e-12) << n;
    if (n <= 49) {
      EXPECT_GT(w.suspended, 0) << n;  // the guard was exercised
    }
  }
}

TEST_F(RlsAvx2, IsChosenAtConstructionAndCanBeSwitchedOff) {
  RecursiveLeastSquares rls(49, 10.0);
  EXPECT_TRUE(rls.uses_avx2());
  rls.set_use_avx2(false);
  EXPECT_FALSE(rls.uses_avx2());
}

TEST(RlsKernelChoice, AskingForAvx2WithoutItThrowsAndEigenAlwaysWorks) {
  RecursiveLeastSquares rls(5, 1.0);
  EXPECT_EQ(rls.uses_avx2(), cpu_has_avx2_fma());
  EXPECT_NO_THROW(rls.set_use_avx2(false));
  if (!cpu_has_avx2_fma()) {
    EXPECT_THROW(rls.set_use_avx2(true), std::invalid_argument);
  }
}

}  // namespace
}  // namespace cncfnn::core
