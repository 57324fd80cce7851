// Forward pass against an independent computation and hand values, analytic
// gradients against central finite differences, and the defined edge cases.
#include "core/fnn_network.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/fnn_defaults.hpp"

namespace cncfnn::core {
namespace {

FnnShape shape_of(int n, int t, int m, TNorm tn) {
  FnnShape s;
  s.inputs = n;
  s.terms = t;
  s.outputs = m;
  s.tnorm = tn;
  return s;
}

/// Random but well-conditioned parameters (ordered centres, moderate widths).
FnnParams random_params(const FnnShape& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FnnParams p(s);
  for (int i = 0; i < s.inputs; ++i) {
    p.wa(i) = 0.8 + 0.3 * u(rng);
    for (int j = 0; j < s.terms; ++j) {
      p.centre(i, j) = term_value(j, s.terms) + 0.3 * u(rng);
      p.sigma(i, j) = default_sigma(s.terms) * (1.0 + 0.3 * u(rng));
    }
  }
  for (int k = 0; k < s.outputs; ++k) {
    for (int l = 0; l < s.rules(); ++l) p.we(k, l) = 6.0 * u(rng);
    p.wf(k) = 0.5 + 0.2 * u(rng);
  }
  return p;
}

/// Straight-from-the-paper evaluation with std::vector, independent of FnnNetwork.
std::vector<double> reference_forward(const FnnShape& s, const FnnParams& p, const std::vector<double>& x) {
  std::vector<std::vector<double>> mu(static_cast<std::size_t>(s.inputs));
  for (int i = 0; i < s.inputs; ++i) {
    const double u = std::clamp(p.wa(i) * x[static_cast<std::size_t>(i)], -kUniverse, kUniverse);
    for (int j = 0; j < s.terms; ++j) {
      mu[static_cast<std::size_t>(i)].push_back(
          std::exp(-std::pow(u - p.centre(i, j), 2) / std::pow(p.sigma(i, j), 2)));
    }
  }
  std::vector<double> d;
  for (int l = 0; l < s.rules(); ++l) {
    double v = s.tnorm == TNorm::kMin ? 1e300 : 1.0;
    int rest = l;
    for (int i = s.inputs - 1; i >= 0; --i) {
      const double m = mu[static_cast<std::size_t>(i)][static_cast<std::size_t>(rest % s.terms)];
      v = s.tnorm == TNorm::kMin ? std::min(v, m) : v * m;
      rest /= s.terms;
    }
    d.push_back(v);
  }
  double sum = 0;
  for (double v : d) sum += v;
  std::vector<double> out;
  for (int k = 0; k < s.outputs; ++k) {
    double f = 0;
    for (int l = 0; l < s.rules(); ++l) f += p.we(k, l) * d[static_cast<std::size_t>(l)] / sum;
    out.push_back(p.wf(k) * f);
  }
  return out;
}

TEST(FnnNetwork, ForwardMatchesHandComputationOnATinyNetwork) {
  // One input, two terms at -6 and 6 with sigma 6, consequents -6 and +6, wf 0.5.
  FnnShape s = shape_of(1, 2, 1, TNorm::kMin);
  FnnParams p(s);
  p.wa << 1.0;
  p.centre << -6.0, 6.0;
  p.sigma << 6.0, 6.0;
  p.we << -6.0, 6.0;
  p.wf << 0.5;
  FnnNetwork net(s, p);
  Eigen::VectorXd x(1);
  x << 3.0;
  // mu1 = exp(-81/36) = 0.105399..., mu2 = exp(-9/36) = 0.778800...
  const double mu1 = 0.10539922456186433, mu2 = 0.77880078307140488;
  const double expected = 0.5 * (-6 * mu1 + 6 * mu2) / (mu1 + mu2);
  EXPECT_NEAR(net.forward(x)(0), expected, 1e-15);
  EXPECT_NEAR(expected, 2.2847824678672946, 1e-12);  // 3 (mu2 - mu1) / (mu1 + mu2)
}

TEST(FnnNetwork, ForwardMatchesIndependentImplementation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-8.0, 8.0);
  for (auto tn : {TNorm::kMin, TNorm::kProduct}) {
    for (int n : {1, 2, 3}) {
      FnnShape s = shape_of(n, n == 3 ? 5 : 7, 2, tn);
      FnnParams p = random_params(s, rng);
      FnnNetwork net(s, p);
      for (int trial = 0; trial < 50; ++trial) {
        std::vector<double> x;
        Eigen::VectorXd xe(n);
        for (int i = 0; i < n; ++i) {
          x.push_back(ux(rng));
          xe(i) = x.back();
        }
        const auto ref = reference_forward(s, p, x);
        const auto& out = net.forward(xe);
        for (int k = 0; k < 2; ++k) EXPECT_NEAR(out(k), ref[static_cast<std::size_t>(k)], 1e-12);
      }
    }
  }
}

TEST(FnnNetwork, DefaultModelIsZeroAtZeroAndFollowsTable1Signs) {
  FnnShape s;
  const std::vector<double> wa{1.0, 1.0}, wf{1.0};
  FnnNetwork net(s, default_params(s, wa, wf));
  Eigen::Vector2d x(0.0, 0.0);
  // Not exactly 0: Table 1 is not quite antisymmetric ((NS, PB) = NM but (PS, NB) = PS),
  // and those far rules fire at about exp(-16 ln 2 * 4).
  EXPECT_NEAR(net.forward(x)(0), 0.0, 1e-9);
  // Force far above the reference (e = PB) with ec = ZO: the table says NB, a feed decrease.
  x << 6.0, 0.0;
  EXPECT_LT(net.forward(x)(0), -5.0);
  x << -6.0, 0.0;
  EXPECT_GT(net.forward(x)(0), 5.0);
  // At every grid point the rule of that cell dominates: nearest label equals Table 1.
  for (int je = 0; je < 7; ++je) {
    for (int jc = 0; jc < 7; ++jc) {
      x << term_value(je, 7), term_value(jc, 7);
      const int label = nearest_term(net.forward(x)(0), 7);
      EXPECT_EQ(label, kZhouTable1[static_cast<std::size_t>(je)][static_cast<std::size_t>(jc)])
          << "e=" << je << " ec=" << jc;
    }
  }
}

TEST(FnnNetwork, InputsOutsideTheUniverseSaturateAtTheEdge) {
  FnnShape s;
  FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
  Eigen::Vector2d edge(6.0, -6.0), far(1e9, -1e9);
  const double at_edge = net.forward(edge)(0);
  const double beyond = net.forward(far)(0);
  EXPECT_DOUBLE_EQ(beyond, at_edge);
  EXPECT_TRUE(net.forward_flags() & kForwardFlagSaturated);
}

TEST(FnnNetwork, NanInputIsTreatedAsZeroAndInfinitySaturates) {
  FnnShape s;
  FnnNetwork net(s, default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d x(nan, 2.0), zero_e(0.0, 2.0);
  const double with_nan = net.forward(x)(0);
  EXPECT_TRUE(std::isfinite(with_nan));
  EXPECT_TRUE(net.forward_flags() & kForwardFlagBadInput);
  EXPECT_DOUBLE_EQ(with_nan, net.forward(zero_e)(0));
  Eigen::Vector2d xi(inf, 0.0), xe(6.0, 0.0);
  const double with_inf = net.forward(xi)(0);
  EXPECT_TRUE(net.forward_flags() & kForwardFlagBadInput);
  EXPECT_DOUBLE_EQ(with_inf, net.forward(xe)(0));
  Eigen::Vector2d both(-inf, nan);
  EXPECT_TRUE(std::isfinite(net.forward(both)(0)));
  // Gradients stay finite too.
  FnnParams g(s);
  Eigen::VectorXd seed = Eigen::VectorXd::Ones(1);
  net.forward(both);
  net.backward(seed, g);
  EXPECT_TRUE(g.all_finite());
}

TEST(FnnNetwork, AllZeroFiringFallsBackToTheNearestRule) {
  FnnShape s;
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
  p.sigma.setConstant(1e-3);  // memberships so narrow that between centres nothing fires
  FnnNetwork net(s, p);
  Eigen::Vector2d x(2.9, -1.2);  // nearest centres: 2 (PS) and -2 (NS)
  const double out = net.forward(x)(0);
  EXPECT_TRUE(net.forward_flags() & kForwardFlagNoFiring);
  const int rule = 4 * 7 + 2;
  EXPECT_DOUBLE_EQ(out, p.we(0, rule));
  FnnParams g(s);
  Eigen::VectorXd seed = Eigen::VectorXd::Ones(1);
  net.backward(seed, g);
  EXPECT_TRUE(g.all_finite());
  EXPECT_EQ(g.centre.cwiseAbs().sum(), 0.0);
}

/// Central finite difference of output k with respect to one parameter entry.
double numeric_derivative(FnnNetwork& net, const Eigen::VectorXd& x, int k, double& param, double h) {
  const double saved = param;
  param = saved + h;
  const double up = net.forward(x)(k);
  param = saved - h;
  const double down = net.forward(x)(k);
  param = saved;
  return (up - down) / (2 * h);
}

/// Checks every analytic dJ/dw against central differences for J = c' o.
/// With FNN5 terms (Lee-Teng) on some or all inputs the small-Gaussian
/// weights w23 of those inputs' terms are checked too.
void check_gradients(TNorm tn, int n, int m, unsigned seed,
                     InputMemberships kinds = MembershipKind::kGaussian) {
  std::mt19937 rng(seed);
  FnnShape s = shape_of(n, n == 3 ? 5 : 7, m, tn);
  s.membership = kinds;
  FnnParams params = random_params(s, rng);
  if (s.any_fnn5()) {
    ASSERT_EQ(params.w23.rows(), s.fnn5_inputs() * s.terms);
    std::uniform_real_distribution<double> jitter(-0.15, 0.15);
    for (Eigen::Index r = 0; r < params.w23.rows(); ++r) {
      for (Eigen::Index k = 0; k < params.w23.cols(); ++k) params.w23(r, k) += jitter(rng);
    }
  }
  FnnNetwork net(s, params);
  std::uniform_real_distribution<double> ux(-4.5, 4.5);
  Eigen::VectorXd c = Eigen::VectorXd::Random(m);
  int checked = 0;
  for (int trial = 0; trial < 8; ++trial) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x(i) = ux(rng);
    net.forward(x);
    FnnParams g(s);
    net.backward(c, g);
    auto cost = [&](double& param, double h) {
      double sum = 0;
      for (int k = 0; k < m; ++k) sum += c(k) * numeric_derivative(net, x, k, param, h);
      return sum;
    };
    FnnParams& p = net.mutable_params();
    const double h = 1e-6;
    auto expect = [&](double analytic, double numeric, const char* what) {
      EXPECT_NEAR(analytic, numeric, 1e-6 * (1.0 + std::abs(numeric))) << what << " trial " << trial;
      ++checked;
    };
    for (int i = 0; i < n; ++i) {
      expect(g.wa(i), cost(p.wa(i), h), "wa");
      for (int j = 0; j < s.terms; ++j) {
        expect(g.centre(i, j), cost(p.centre(i, j), h), "centre");
        expect(g.sigma(i, j), cost(p.sigma(i, j), h), "sigma");
        const int row = s.fnn5_row(i, j);
        for (int k = 0; k < kFnn5Components && row >= 0; ++k) {
          expect(g.w23(row, k), cost(p.w23(row, k), h), "w23");
        }
      }
    }
    for (int k = 0; k < m; ++k) {
      expect(g.wf(k), cost(p.wf(k), h), "wf");
      for (int l = 0; l < s.rules(); ++l) expect(g.we(k, l), cost(p.we(k, l), h), "we");
    }
    net.forward(x);
  }
  EXPECT_GT(checked, s.any_fnn5() ? 500 : 100);
}

TEST(FnnNetworkGradient, MinTNormMatchesFiniteDifferencesSingleOutput) { check_gradients(TNorm::kMin, 2, 1, 1); }
TEST(FnnNetworkGradient, MinTNormMatchesFiniteDifferencesThreeInputsTwoOutputs) {
  check_gradients(TNorm::kMin, 3, 2, 2);
}
TEST(FnnNetworkGradient, ProductTNormMatchesFiniteDifferences) { check_gradients(TNorm::kProduct, 2, 1, 3); }
TEST(FnnNetworkGradient, ProductTNormMatchesFiniteDifferencesThreeInputsTwoOutputs) {
  check_gradients(TNorm::kProduct, 3, 2, 4);
}

TEST(FnnNetworkGradient, PapersEquation14WithoutCrossTermsDisagreesWithFiniteDifferences) {
  // Eq. (14) keeps only delta_e * sum_{i!=j} d_i / sum(d)^2. For one output that is
  // delta_f We_j (sum(d) - d_j) / sum(d)^2, missing -delta_f (f - We_j p_j) / sum(d).
  std::mt19937 rng(11);
  FnnShape s = shape_of(2, 7, 1, TNorm::kProduct);
  FnnNetwork net(s, random_params(s, rng));
  Eigen::Vector2d x(1.3, -0.7);
  net.forward(x);
  const auto& d = net.firing();
  const double sum = net.firing_sum();
  const double f = net.pre_gain_output()(0);
  const double wf = net.params().wf(0);
  double max_gap = 0;
  for (int l = 0; l < s.rules(); ++l) {
    const double we = net.params().we(0, l);
    const double paper = wf * we * (sum - d(l)) / (sum * sum);
    const double correct = wf * (we - f) / sum;
    max_gap = std::max(max_gap, std::abs(paper - correct));
  }
  EXPECT_GT(max_gap, 1e-3);  // the dropped term matters
}

TEST(FnnNetworkGradient, MinTieGoesToTheLowestInputIndex) {
  FnnShape s = shape_of(2, 7, 1, TNorm::kMin);
  FnnParams p = default_params(s, std::vector<double>{1.0, 1.0}, std::vector<double>{1.0});
  for (int a = 0; a < 7; ++a) {  // consequents symmetric under swapping the inputs
    for (int b = 0; b <= a; ++b) {
      p.we(0, 7 * a + b) = std::sin(1.0 + a + 3.0 * b);
      p.we(0, 7 * b + a) = p.we(0, 7 * a + b);
    }
  }
  FnnNetwork net(s, p);
  Eigen::Vector2d x(0.7, 0.7);  // identical memberships on both inputs: diagonal rules tie
  net.forward(x);
  FnnParams g(s);
  Eigen::VectorXd seed = Eigen::VectorXd::Ones(1);
  net.backward(seed, g);
  // Inputs and consequents are symmetric, so the off-diagonal rules contribute
  // equally to both rows and only the tie rule breaks the symmetry: the diagonal
  // rules (same term on both inputs) route to input 0 alone.
  FnnParams expected_diff(s);
  const auto& mu = net.membership();
  const double sum = net.firing_sum();
  const double f = net.pre_gain_output()(0);
  for (int j = 0; j < 7; ++j) {
    const double dd = (net.params().we(0, 8 * j) - f) / sum;  // rule (j, j), wf = 1
    const double r = 0.7 - net.params().centre(0, j);
    const double s2 = net.params().sigma(0, j) * net.params().sigma(0, j);
    expected_diff.centre(0, j) = dd * mu(0, j) * 2 * r / s2;
  }
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(g.centre(0, j) - g.centre(1, j), expected_diff.centre(0, j), 1e-12) << j;
  }
  EXPECT_GT(expected_diff.centre.cwiseAbs().sum(), 1e-3);
}

TEST(FnnNetwork, RejectsParametersOfTheWrongSize) {
  FnnShape s;
  FnnShape other = shape_of(3, 7, 1, TNorm::kMin);
  EXPECT_THROW(FnnNetwork(s, FnnParams(other)), std::invalid_argument);
  FnnShape bad = shape_of(5, 9, 1, TNorm::kMin);
  EXPECT_THROW(FnnNetwork{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core

namespace cncfnn::core {

TEST(FnnNetworkGradient, Fnn5TermsMinTNormMatchFiniteDifferences) {
  check_gradients(TNorm::kMin, 2, 1, 21, MembershipKind::kFnn5);
}
TEST(FnnNetworkGradient, Fnn5TermsProductTNormThreeInputsTwoOutputsMatchFiniteDifferences) {
  check_gradients(TNorm::kProduct, 3, 2, 22, MembershipKind::kFnn5);
}
// Mixed networks: each input's terms by their own family, w23 rows only for the FNN5 inputs.
constexpr auto kG = MembershipKind::kGaussian;
constexpr auto kF = MembershipKind::kFnn5;
TEST(FnnNetworkGradient, MixedGaussianThenFnn5MinTNormMatchFiniteDifferences) {
  check_gradients(TNorm::kMin, 2, 1, 24, InputMemberships::per_input({kG, kF}));
}
TEST(FnnNetworkGradient, MixedFnn5ThenGaussianMinTNormMatchFiniteDifferences) {
  check_gradients(TNorm::kMin, 2, 1, 25, InputMemberships::per_input({kF, kG}));
}
TEST(FnnNetworkGradient, MixedGaussianThenFnn5ProductTNormMatchFiniteDifferences) {
  check_gradients(TNorm::kProduct, 2, 1, 26, InputMemberships::per_input({kG, kF}));
}
TEST(FnnNetworkGradient, MixedThreeInputsTwoOutputsProductTNormMatchFiniteDifferences) {
  check_gradients(TNorm::kProduct, 3, 2, 27, InputMemberships::per_input({kF, kG, kF}));
}

TEST(FnnShape, Fnn5RowsCountOnlyTheFnn5InputsInInputOrder) {
  FnnShape s = shape_of(3, 5, 1, TNorm::kMin);
  s.membership = InputMemberships::per_input({kF, kG, kF});
  EXPECT_TRUE(s.any_fnn5());
  EXPECT_FALSE(s.all_fnn5());
  EXPECT_EQ(s.fnn5_inputs(), 2);
  EXPECT_EQ(s.fnn5_row(0, 3), 3);
  EXPECT_EQ(s.fnn5_row(1, 3), -1);
  EXPECT_EQ(s.fnn5_row(2, 3), 8);
  EXPECT_EQ(FnnParams(s).w23.rows(), 10);
  EXPECT_TRUE(FnnParams(s).matches(s));
  FnnShape all = s;
  all.membership = kF;
  EXPECT_FALSE(FnnParams(s).matches(all));  // 10 rows, all-FNN5 needs 15
  FnnShape none = s;
  none.membership = kG;
  EXPECT_EQ(FnnParams(none).w23.size(), 0);
  EXPECT_FALSE(FnnParams(s).matches(none));
  EXPECT_EQ(membership_list(s), "fnn5,gaussian,fnn5");
}

TEST(FnnShape, EqualityComparesTheMembershipOfTheShapesInputsOnly) {
  FnnShape a = shape_of(2, 7, 1, TNorm::kMin);
  FnnShape b = a;
  a.membership = kF;                                           // all four slots FNN5
  b.membership = InputMemberships::per_input({kF, kF});  // slots 2, 3 Gaussian
  EXPECT_EQ(a, b);
  b.membership.set(1, kG);
  EXPECT_NE(a, b);
}

// A network given "Gaussian" for every input, one input at a time, is today's
// Gaussian network: the same kernel and the same bits in every layer and gradient.
TEST(FnnNetwork, PerInputChoiceWithEveryInputGaussianIsBitIdenticalToTheGaussianNetwork) {
  for (const FnnShape base : {shape_of(2, 7, 1, TNorm::kMin), shape_of(3, 5, 2, TNorm::kProduct)}) {
    std::mt19937 rng(31);
    FnnShape per_input = base;
    for (int i = 0; i < base.inputs; ++i) per_input.membership.set(i, kG);
    const FnnParams p = random_params(base, rng);
    FnnNetwork a(base, p);
    FnnNetwork b(per_input, p);
    EXPECT_EQ(a.kernel(), b.kernel());
    EXPECT_EQ(b.fnn5_term_count(), 0);
    std::uniform_real_distribution<double> ux(-7.0, 7.0);
    Eigen::VectorXd seed = Eigen::VectorXd::Ones(base.outputs);
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd x(base.inputs);
      for (int i = 0; i < base.inputs; ++i) x(i) = ux(rng);
      const Eigen::VectorXd oa = a.forward(x);
      const Eigen::VectorXd ob = b.forward(x);
      EXPECT_TRUE(oa == ob) << trial;
      EXPECT_TRUE(a.membership() == b.membership()) << trial;
      FnnParams ga(base), gb(per_input);
      a.backward(seed, ga);
      b.backward(seed, gb);
      EXPECT_TRUE(ga.wa == gb.wa && ga.centre == gb.centre && ga.sigma == gb.sigma && ga.we == gb.we &&
                  ga.wf == gb.wf)
          << trial;
    }
  }
}

// In a mixed network the Gaussian input's memberships are exactly the
// Gaussian network's and the FNN5 input's exactly the all-FNN5 network's.
TEST(FnnNetwork, MixedNetworkTakesEachInputsMembershipsFromItsOwnFamily) {
  std::mt19937 rng(32);
  const FnnShape gauss = shape_of(2, 7, 1, TNorm::kMin);
  const FnnParams pg = random_params(gauss, rng);
  for (int fnn5_input = 0; fnn5_input < 2; ++fnn5_input) {
    FnnShape mixed = gauss;
    mixed.membership.set(fnn5_input, kF);
    FnnShape all = gauss;
    all.membership = kF;
    FnnParams pm(mixed), pa(all);
    for (FnnParams* q : {&pm, &pa}) {
      q->wa = pg.wa;
      q->centre = pg.centre;
      q->sigma = pg.sigma;
      q->we = pg.we;
      q->wf = pg.wf;
    }
    pa.w23.block(fnn5_input * 7, 0, 7, kFnn5Components) = pm.w23;
    FnnNetwork g(gauss, pg), m(mixed, pm), f(all, pa);
    g.set_kernel(ForwardKernel::kGeneric);  // the generic path's exp, as the mixed network's Gaussian rows
    EXPECT_EQ(m.kernel(), ForwardKernel::kGeneric);
    EXPECT_EQ(m.fnn5_term_count(), 7);
    std::uniform_real_distribution<double> ux(-5.0, 5.0);
    for (int trial = 0; trial < 30; ++trial) {
      const Eigen::Vector2d x(ux(rng), ux(rng));
      g.forward(x);
      m.forward(x);
      f.forward(x);
      const int gaussian_input = 1 - fnn5_input;
      EXPECT_TRUE(m.membership().row(gaussian_input) == g.membership().row(gaussian_input)) << trial;
      EXPECT_TRUE(m.membership().row(fnn5_input) == f.membership().row(fnn5_input)) << trial;
    }
  }
}

// Untrained FNN5 parameters give the Gaussian network's memberships under
// eq. (22): the w23 rows are the least-squares fit of exp(-t^2) on the term's
// interval |t| <= 2, and min-max normalisation over the interval maps it to
// (g - e^-4) / (1 - e^-4), 0 outside (the price of eq. 22: compact support).
TEST(FnnNetwork, Fnn5TermsStartAsTheMinMaxNormalisedGaussianNetwork) {
  std::mt19937 rng(23);
  FnnShape gauss = shape_of(2, 7, 1, TNorm::kProduct);
  FnnShape fnn5 = gauss;
  fnn5.membership = MembershipKind::kFnn5;
  const FnnParams pg = random_params(gauss, rng);
  FnnParams p5(fnn5);
  p5.wa = pg.wa;
  p5.centre = pg.centre;
  p5.sigma = pg.sigma;
  p5.we = pg.we;
  p5.wf = pg.wf;
  FnnNetwork a(gauss, pg);
  FnnNetwork b(fnn5, p5);
  const double floor = std::exp(-4.0);
  std::uniform_real_distribution<double> ux(-4.0, 4.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d x(ux(rng), ux(rng));
    a.forward(x);
    b.forward(x);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double expected = std::max(0.0, (a.membership()(i, j) - floor) / (1.0 - floor));
        EXPECT_NEAR(b.membership()(i, j), expected, 3e-3) << "trial " << trial << " term " << i << "," << j;
      }
    }
  }
}

}  // namespace cncfnn::core
