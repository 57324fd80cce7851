// Every forward kernel computes the same network as the generic path: outputs
// within 1e-14 (relative to the output's scale), every cached layer and the
// gradient alike, on random inputs and parameter sets; the dispatch picks each
// kernel where it applies; the kernels allocate nothing.
#include "core/forward_kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/fnn_defaults.hpp"
#include "core/fnn_network.hpp"
#include "tests/support/allocation_counter.hpp"
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
#include "core/gaussian_min_2x7_avx2.hpp"
#endif

namespace cncfnn::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

FnnShape default_shape(int outputs = 1) {
  FnnShape s;
  s.outputs = outputs;
  return s;
}

std::vector<ForwardKernel> fast_kernels() {
  std::vector<ForwardKernel> ks;
  for (auto k : {ForwardKernel::kFixed2x7, ForwardKernel::kAvx2Fma2x7}) {
    if (forward_kernel_supported(k, default_shape())) ks.push_back(k);
  }
  return ks;
}

/// Parameter families the fast kernels must reproduce.
enum class Family { kDefault, kTrainedLike, kWildWidths, kNarrow };

FnnParams make_params(Family family, const FnnShape& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0},
                               std::vector<double>(static_cast<std::size_t>(s.outputs), 1.0));
  if (family == Family::kDefault) return p;
  for (int i = 0; i < s.inputs; ++i) {
    p.wa(i) = (family == Family::kWildWidths ? 3.0 : 1.0) * u(rng);  // either sign
    for (int j = 0; j < s.terms; ++j) {
      switch (family) {
        case Family::kTrainedLike:  // centres moved, widths unequal
          p.centre(i, j) += 0.8 * u(rng);
          p.sigma(i, j) *= std::exp(0.5 * u(rng));
          break;
        case Family::kWildWidths:  // crossed centres, widths over two decades
          p.centre(i, j) = 6.0 * u(rng);
          p.sigma(i, j) = std::pow(10.0, 1.0 * u(rng));
          break;
        case Family::kNarrow:  // memberships underflow away from the centres
          p.centre(i, j) += 0.3 * u(rng);
          p.sigma(i, j) = 0.02 + 0.05 * (u(rng) + 1.0);
          break;
        case Family::kDefault: break;
      }
    }
  }
  for (int k = 0; k < s.outputs; ++k) {
    for (int l = 0; l < s.rules(); ++l) p.we(k, l) = 6.0 * u(rng);
    p.wf(k) = 2.0 * u(rng);
  }
  return p;
}

/// |a - b| over the size the output would have without cancellation.
double output_error(const FnnNetwork& ref, const FnnNetwork& fast, int k) {
  double scale = 0.0;
  for (int l = 0; l < ref.rules(); ++l) {
    scale += std::abs(ref.params().wf(k) * ref.params().we(k, l)) * ref.normalized_firing()(l);
  }
  scale = std::max(scale, std::abs(ref.output()(k)));
  const double diff = std::abs(fast.output()(k) - ref.output()(k));
  return scale > 0.0 ? diff / scale : diff;
}

/// The generic path's exp (Eigen's) returns about 1e-308 for every argument
/// below -709.78, the fast one the true value (0 or subnormal, like std::exp).
constexpr double kEigenExpFloor = 1e-300;

/// Relative difference; two values both below the floor count as equal.
double layer_error(double ref, double fast) {
  if (std::abs(ref) < kEigenExpFloor && std::abs(fast) < kEigenExpFloor) return 0.0;
  return std::abs(fast - ref) / std::max(std::abs(ref), std::abs(fast));
}

/// Largest gradient difference over the largest gradient entry: entries that
/// are sums cancelling to ~1e-15 (a nearly one-hot p) are noise in either path.
double max_grad_error(const FnnParams& a, const FnnParams& b) {
  double diff = 0.0, scale = 1e-300;
  auto cmp = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    scale = std::max(scale, x.cwiseAbs().maxCoeff());
    diff = std::max(diff, (x - y).cwiseAbs().maxCoeff());
  };
  cmp(a.wa, b.wa);
  cmp(a.centre, b.centre);
  cmp(a.sigma, b.sigma);
  cmp(a.we, b.we);
  cmp(a.wf, b.wf);
  return diff / scale;
}

struct Comparison {
  double output = 0.0, normalized = 0.0, layers = 0.0, gradient = 0.0;
  int flag_mismatches = 0, compared = 0, no_firing = 0;
  int exact_reference = 0;  // inputs where no membership hit Eigen's exp floor
};

Comparison compare(ForwardKernel kernel, Family family, int outputs, int inputs_per_set) {
  const FnnShape s = default_shape(outputs);
  std::mt19937 rng(static_cast<unsigned>(7 + static_cast<int>(family) * 31 + outputs));
  std::uniform_real_distribution<double> ux(-8.0, 8.0);
  Comparison c;
  for (int set = 0; set < 20; ++set) {
    const FnnParams p = make_params(family, s, rng);
    FnnNetwork ref(s, p), fast(s, p);
    ref.set_kernel(ForwardKernel::kGeneric);
    fast.set_kernel(kernel);
    FnnParams gr(s), gf(s);
    Eigen::VectorXd x(2), seed = Eigen::VectorXd::Ones(outputs);
    for (int k = 0; k < inputs_per_set; ++k) {
      x << ux(rng), ux(rng);
      if (k % 97 == 1) x(k % 2) = kNan;
      if (k % 89 == 2) x(k % 2) = (k % 4 < 2 ? 1.0 : -1.0) * kInf;
      if (k % 83 == 3) x(k % 2) = 1e300;
      ref.forward(x);
      fast.forward(x);
      ++c.compared;
      if (ref.forward_flags() != fast.forward_flags()) ++c.flag_mismatches;
      if ((ref.forward_flags() & kForwardFlagNoFiring) != 0) ++c.no_firing;
      for (int o = 0; o < outputs; ++o) c.output = std::max(c.output, output_error(ref, fast, o));
      // p sums to one: its absolute error is what the output sees.
      c.normalized = std::max(c.normalized,
                              (ref.normalized_firing() - fast.normalized_firing()).cwiseAbs().maxCoeff());
      for (int i = 0; i < 14; ++i) {
        c.layers = std::max(c.layers, layer_error(ref.membership()(i), fast.membership()(i)));
      }
      for (int l = 0; l < 49; ++l) {
        c.layers = std::max(c.layers, layer_error(ref.firing()(l), fast.firing()(l)));
      }
      // sum(d) may hold up to 49 floor values (about 6e-309 each) that the fast path has as 0.
      c.layers = std::max(c.layers, std::max(0.0, std::abs(ref.firing_sum() - fast.firing_sum()) - 49 * 6e-309) /
                                        ref.firing_sum());
      // Where a membership sits on Eigen's floor, p and the gradient pick up
      // floor / sum(d), which is the reference's error: compare those elsewhere.
      if (ref.membership().minCoeff() < kEigenExpFloor) continue;
      ++c.exact_reference;
      for (int l = 0; l < 49; ++l) {
        c.layers = std::max(c.layers, layer_error(ref.normalized_firing()(l), fast.normalized_firing()(l)));
      }
      ref.backward(seed, gr);
      fast.backward(seed, gf);
      c.gradient = std::max(c.gradient, max_grad_error(gr, gf));
    }
  }
  return c;
}

TEST(ForwardKernel, DefaultShapePicksAvx2WhereTheCpuHasItElseTheFixedKernel) {
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#if defined(__x86_64__)
  EXPECT_EQ(cpu_has_avx2_fma(), avx2);
#else
  EXPECT_FALSE(cpu_has_avx2_fma());
#endif
  const FnnNetwork net(default_shape());
  EXPECT_EQ(net.kernel(), cpu_has_avx2_fma() ? ForwardKernel::kAvx2Fma2x7 : ForwardKernel::kFixed2x7)
      << to_string(net.kernel());
  EXPECT_EQ(FnnNetwork(default_shape(2)).kernel(), net.kernel());  // several outputs too
}

TEST(ForwardKernel, OtherShapesAndFnn5OnAnyInputUseTheGenericKernelAndRefuseTheFastOnes) {
  std::vector<FnnShape> shapes(6, default_shape());
  shapes[0].tnorm = TNorm::kProduct;
  shapes[1].inputs = 3;
  shapes[2].terms = 5;
  shapes[3].membership = MembershipKind::kFnn5;
  shapes[4].membership.set(0, MembershipKind::kFnn5);  // mixed: FNN5 e, Gaussian ec
  shapes[5].membership.set(1, MembershipKind::kFnn5);  // and the reverse
  for (const auto& s : shapes) {
    FnnNetwork net(s);
    EXPECT_EQ(net.kernel(), ForwardKernel::kGeneric);
    for (auto k : {ForwardKernel::kFixed2x7, ForwardKernel::kAvx2Fma2x7}) {
      EXPECT_FALSE(forward_kernel_supported(k, s));
      EXPECT_THROW(net.set_kernel(k), std::invalid_argument);
    }
    EXPECT_EQ(net.kernel(), ForwardKernel::kGeneric);
  }
}

TEST(ForwardKernel, SetKernelSelectsEachSupportedKernelAndNamesAnUnsupportedOne) {
  FnnNetwork net(default_shape());
  for (auto k : {ForwardKernel::kGeneric, ForwardKernel::kFixed2x7, ForwardKernel::kAvx2Fma2x7}) {
    if (forward_kernel_supported(k, default_shape())) {
      net.set_kernel(k);
      EXPECT_EQ(net.kernel(), k);
    } else {
      try {
        net.set_kernel(k);
        ADD_FAILURE() << "accepted " << to_string(k);
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(to_string(k)), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_EQ(to_string(ForwardKernel::kAvx2Fma2x7), "avx2-fma-2x7");
}

TEST(ForwardKernel, EveryFastKernelMatchesTheGenericPathOnRandomInputsAndParameterSets) {
  for (auto kernel : fast_kernels()) {
    for (auto family : {Family::kDefault, Family::kTrainedLike, Family::kWildWidths, Family::kNarrow}) {
      for (int outputs : {1, 2}) {
        const Comparison c = compare(kernel, family, outputs, 500);
        SCOPED_TRACE(std::string(to_string(kernel)) + " family " + std::to_string(static_cast<int>(family)) +
                     " outputs " + std::to_string(outputs));
        EXPECT_EQ(c.compared, 20 * 500);
        EXPECT_EQ(c.flag_mismatches, 0);
        EXPECT_LE(c.output, 1e-14);
        EXPECT_LE(c.normalized, 1e-15);
        EXPECT_LE(c.layers, 1e-14);
        EXPECT_LE(c.gradient, 1e-12);
        if (family != Family::kNarrow) {
          EXPECT_GT(c.exact_reference, 1000);
        }
        std::printf("%-12s family %d outputs %d: worst output %.2g, p %.2g, layers %.2g, gradient %.2g; "
                    "%d of %d with an exact reference, %d winner-takes-all\n",
                    std::string(to_string(kernel)).c_str(), static_cast<int>(family), outputs, c.output,
                    c.normalized, c.layers, c.gradient, c.exact_reference, c.compared, c.no_firing);
        if (family == Family::kNarrow) {
          EXPECT_GT(c.no_firing, 0);  // winner-takes-all exercised
        }
        if (family == Family::kDefault) {
          EXPECT_EQ(c.no_firing, 0);
        }
      }
    }
  }
}

TEST(ForwardKernel, EveryKernelEvaluatesTheEdgeInputsLikeTheGenericPath) {
  const FnnShape s = default_shape();
  const FnnParams p = default_params(s, std::vector<double>{1.0, -1.0}, std::vector<double>{1.0});
  const std::vector<std::array<double, 2>> xs = {
      {0.0, 0.0}, {-0.0, 6.0}, {6.0, -6.0}, {kNan, 1.0}, {kInf, -kInf}, {-kInf, kNan},
      {1e308, -1e308}, {std::numeric_limits<double>::denorm_min(), 2.0}, {3.0, 3.0}};
  for (auto kernel : fast_kernels()) {
    FnnNetwork ref(s, p), fast(s, p);
    ref.set_kernel(ForwardKernel::kGeneric);
    fast.set_kernel(kernel);
    for (const auto& xv : xs) {
      Eigen::Vector2d x(xv[0], xv[1]);
      const double o_ref = ref.forward(x)(0);
      const double o_fast = fast.forward(x)(0);
      EXPECT_TRUE(std::isfinite(o_fast));
      EXPECT_NEAR(o_fast, o_ref, 1e-14 * 6.0) << to_string(kernel) << " at " << xv[0] << ", " << xv[1];
      EXPECT_EQ(fast.forward_flags(), ref.forward_flags());
    }
  }
}

#if defined(CNCFNN_HAVE_AVX2_KERNEL)
TEST(ForwardKernel, Avx2RoutingThroughTheMinEqualsTheGenericLoopToTheBitTiesIncluded) {
  if (!cpu_has_avx2_fma()) GTEST_SKIP() << "no AVX2+FMA on this CPU";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 6);
  int ties = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double mu[14], dp[49], fast[14], slow[14] = {};
    for (double& m : mu) m = u(rng) * (trial % 3 == 0 ? 1e-200 : 1.0);
    for (int k = 0; k < 3; ++k) mu[2 * pick(rng) + 1] = mu[2 * pick(rng)];  // exact ties
    for (double& d : dp) d = 6.0 * (u(rng) - 0.5);
    const double mean = 0.3 * (u(rng) - 0.5), sum = 1e-3 + u(rng);
    // The generic loop of FnnNetwork::backward for 2 inputs: rule 7a + b, strict '<'.
    for (int a = 0; a < 7; ++a) {
      for (int b = 0; b < 7; ++b) {
        const double dd = (dp[7 * a + b] - mean) / sum;
        if (mu[2 * b + 1] < mu[2 * a]) {
          slow[2 * b + 1] += dd;
        } else {
          slow[2 * a] += dd;
          if (mu[2 * b + 1] == mu[2 * a]) ++ties;
        }
      }
    }
    avx2::route_min_2x7(mu, dp, mean, sum, fast);
    for (int k = 0; k < 14; ++k) ASSERT_EQ(fast[k], slow[k]) << "trial " << trial << " entry " << k;
  }
  EXPECT_GT(ties, 1000);
}
#endif

TEST(ForwardKernel, EveryKernelAllocatesNothingInForwardAndBackward) {
  const FnnShape s = default_shape();
  std::mt19937 rng(3);
  const FnnParams p = make_params(Family::kTrainedLike, s, rng);
  for (auto kernel : {ForwardKernel::kGeneric, ForwardKernel::kFixed2x7, ForwardKernel::kAvx2Fma2x7}) {
    if (!forward_kernel_supported(kernel, s)) continue;
    FnnNetwork net(s, p);
    net.set_kernel(kernel);
    FnnParams g(s);
    Eigen::VectorXd x(2), seed = Eigen::VectorXd::Ones(1);
    std::uniform_real_distribution<double> u(-7.0, 7.0);
    double sink = 0.0;
    test::arm_allocation_counter();
    for (int k = 0; k < 20000; ++k) {
      x << u(rng), u(rng);
      sink += net.forward(x)(0);
      net.backward(seed, g);
    }
    EXPECT_EQ(test::disarm_allocation_counter(), 0u) << to_string(kernel);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace cncfnn::core
