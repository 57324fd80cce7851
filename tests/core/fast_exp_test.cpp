// The AVX2 kernel's exp against std::exp over its whole domain (x <= 0):
// at most 1 ulp apart everywhere, gradual underflow and the 0 / -inf / NaN
// cases included. Skipped on CPUs without AVX2+FMA (the kernel is never used there).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "core/forward_kernel.hpp"
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
#include "core/gaussian_min_2x7_avx2.hpp"
#endif

namespace cncfnn::core {
namespace {

/// Distance in units in the last place between two non-negative doubles
/// (adjacent doubles, subnormals included, differ by one in their bit pattern).
std::int64_t ulp_distance(double a, double b) {
  const auto ia = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(a));
  const auto ib = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(b));
  return ia > ib ? ia - ib : ib - ia;
}

std::vector<double> fast_exp(const std::vector<double>& x) {
  std::vector<double> y(x.size(), -1.0);
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  avx2::exp_nonpositive(x.data(), y.data(), static_cast<int>(x.size()));
#endif
  return y;
}

std::int64_t worst_ulp(const std::vector<double>& x) {
  const std::vector<double> y = fast_exp(x);
  std::int64_t worst = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double want = std::exp(x[k]);
    EXPECT_GE(y[k], 0.0) << "x = " << x[k];
    const std::int64_t d = ulp_distance(y[k], want);
    EXPECT_LE(d, 1) << "x = " << x[k] << ": " << y[k] << " vs std::exp " << want;
    worst = std::max(worst, d);
  }
  return worst;
}

class FastExp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!cpu_has_avx2_fma()) GTEST_SKIP() << "no AVX2+FMA on this CPU: the kernel is not used";
  }
};

TEST_F(FastExp, WithinOneUlpOfStdExpOnADenseGridFromZeroToBeyondUnderflow) {
  std::vector<double> x;
  const int n = 1 << 20;
  for (int k = 0; k <= n; ++k) x.push_back(-750.0 * k / n);
  const auto worst = worst_ulp(x);
  RecordProperty("worst_ulp_grid", static_cast<int>(worst));
  std::printf("worst ulp on the grid: %lld\n", static_cast<long long>(worst));
}

TEST_F(FastExp, WithinOneUlpOfStdExpOnRandomArgumentsOfEveryMagnitude) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mant(0.0, 1.0);
  std::uniform_int_distribution<int> expo(-1074, 9);  // |x| from the least subnormal to ~750
  std::vector<double> x;
  for (int k = 0; k < 400000; ++k) x.push_back(-std::ldexp(1.0 + mant(rng), expo(rng)));
  const auto worst = worst_ulp(x);
  std::printf("worst ulp on random magnitudes: %lld\n", static_cast<long long>(worst));
}

TEST_F(FastExp, ReductionBoundariesAndUnderflowEdgesMatchStdExp) {
  std::vector<double> x = {0.0, -0.0, -std::numeric_limits<double>::denorm_min(), -1e-300,
                           -std::numeric_limits<double>::epsilon(), -0.5 * std::log(2.0)};
  // Around every multiple of ln2/2 (where the reduction changes n) up to -746.
  for (int k = 1; k <= 2154; ++k) {
    double v = std::nextafter(std::nextafter(-0.5 * std::log(2.0) * k, 0.0), 0.0);
    for (int s = 0; s < 5; ++s, v = std::nextafter(v, -1e9)) x.push_back(v);  // 2 ulp either side
  }
  // The last normal result, the last subnormal results and the first 0.
  for (double b : {-708.3964185322641, -745.1332191019411, -744.44007192138122, -745.0}) {
    double v = b;
    for (int k = 0; k < 64; ++k, v = std::nextafter(v, -1e9)) x.push_back(v);
  }
  worst_ulp(x);
}

TEST_F(FastExp, FarBelowUnderflowIsZeroMinusInfinityIsZeroAndNanStaysNan) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> y = fast_exp({-745.2, -746.0, -800.0, -1e300, -inf,
                                          std::numeric_limits<double>::quiet_NaN(), 0.0, -1.0, -2.0, -3.0});
  for (int k = 0; k < 5; ++k) EXPECT_EQ(y[static_cast<std::size_t>(k)], 0.0) << k;
  EXPECT_TRUE(std::isnan(y[5]));
  EXPECT_EQ(y[6], 1.0);  // exact
  EXPECT_LE(ulp_distance(y[9], std::exp(-3.0)), 1);  // scalar tail of a 10-element call
}

}  // namespace
}  // namespace cncfnn::core
