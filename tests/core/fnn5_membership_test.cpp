#include "core/fnn5_membership.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace cncfnn::core {
namespace {

Fnn5Membership random_term(std::mt19937& rng, int components) {
  std::uniform_real_distribution<double> w(-1.0, 2.0);
  std::vector<double> weights(static_cast<std::size_t>(components));
  for (double& v : weights) {
    v = w(rng);
  }
  return Fnn5Membership(0.3, 0.7, 0.6, weights, w(rng));
}

double central(auto&& f, double x, double h) { return (f(x + h) - f(x - h)) / (2.0 * h); }

}  // namespace

TEST(Fnn5Membership, DefaultConstructionReproducesTheGaussianTerm) {
  const Fnn5Membership term(1.5, 0.4);
  EXPECT_EQ(term.component_count(), 9);
  double worst = 0.0;
  for (int i = 0; i <= 400; ++i) {
    const double x = term.lower() + (term.upper() - term.lower()) * i / 400.0;
    const double d = (x - 1.5) / 0.4;
    worst = std::max(worst, std::abs(term.value(x) - std::exp(-d * d)));
  }
  EXPECT_LT(worst, 2e-3);
}

TEST(Fnn5Membership, ComponentsAreSpreadOverTwoSigmaEitherSide) {
  const Fnn5Membership term(0.0, 2.0, 17, 0.6);
  EXPECT_DOUBLE_EQ(term.component_centre(0), -4.0);
  EXPECT_DOUBLE_EQ(term.component_centre(8), 0.0);
  EXPECT_DOUBLE_EQ(term.component_centre(16), 4.0);
  EXPECT_DOUBLE_EQ(term.component_sigma(), 1.2);  // Example 1's sigma_i
}

TEST(Fnn5Membership, MinMaxNormalisationKeepsEveryValueWithinUnitIntervalOnItsInterval) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    Fnn5Membership term = random_term(rng, 3 + trial % 12);
    const Fnn5NormaliseResult r = term.normalise(Fnn5Normalisation::kMinMax);
    ASSERT_TRUE(r.applied);
    double lo = 1e9;
    double hi = -1e9;
    for (int i = 0; i <= 20000; ++i) {
      const double x = term.lower() + (term.upper() - term.lower()) * i / 20000.0;
      lo = std::min(lo, term.value(x));
      hi = std::max(hi, term.value(x));
    }
    // Within [0, 1] and tight: the extrema search found the true extrema.
    EXPECT_GE(lo, -1e-12) << "trial " << trial;
    EXPECT_LE(hi, 1.0 + 1e-12) << "trial " << trial;
    EXPECT_NEAR(lo, 0.0, 1e-6) << "trial " << trial;
    EXPECT_NEAR(hi, 1.0, 1e-6) << "trial " << trial;
  }
}

TEST(Fnn5Membership, NormalisationIsAnAffineMapOfTheOldValues) {
  std::mt19937 rng(3);
  Fnn5Membership term = random_term(rng, 9);
  const Fnn5Membership before = term;
  const Fnn5NormaliseResult r = term.normalise(Fnn5Normalisation::kMinMax);
  for (double x = term.lower(); x <= term.upper(); x += 0.05) {
    EXPECT_NEAR(term.raw(x), (before.raw(x) - r.shift) / r.scale, 1e-12);
  }
}

TEST(Fnn5Membership, ContainUnitNormalisationLeavesATermInsideUnitIntervalUntouched) {
  Fnn5Membership term(0.0, 1.0);  // the fitted Gaussian lies in [0.018, 1.00]
  const Fnn5Membership before = term;
  const Fnn5NormaliseResult r = term.normalise(Fnn5Normalisation::kContainUnit);
  if (r.applied) {  // the fit may overshoot 1 by a hair; then it is only rescaled
    EXPECT_EQ(r.shift, 0.0);
    EXPECT_LT(r.scale, 1.01);
  } else {
    EXPECT_EQ(term.raw(0.3), before.raw(0.3));
  }
  std::mt19937 rng(5);
  Fnn5Membership wild = random_term(rng, 9);
  ASSERT_TRUE(wild.normalise(Fnn5Normalisation::kContainUnit).applied);
  const auto e = wild.extrema();
  EXPECT_GE(e.min_value, -1e-12);
  EXPECT_LE(e.max_value, 1.0 + 1e-12);
}

TEST(Fnn5Membership, DerivativeMatchesCentralDifference) {
  std::mt19937 rng(11);
  const Fnn5Membership term = random_term(rng, 9);
  for (double x = term.lower() + 0.01; x < term.upper(); x += 0.037) {
    const double fd = central([&](double v) { return term.value(v); }, x, 1e-6);
    EXPECT_NEAR(term.derivative(x), fd, 1e-6 * (1.0 + std::abs(fd))) << "x = " << x;
  }
}

TEST(Fnn5Membership, ParameterGradientMatchesCentralDifference) {
  std::mt19937 rng(13);
  const Fnn5Membership base = random_term(rng, 7);
  const double h = 1e-6;
  Fnn5Gradient g;
  for (double x = base.lower() + 0.013; x < base.upper(); x += 0.11) {
    base.gradient(x, g);
    auto at = [&](auto&& mutate) {
      Fnn5Membership plus = base;
      Fnn5Membership minus = base;
      mutate(plus, h);
      mutate(minus, -h);
      return (plus.value(x) - minus.value(x)) / (2.0 * h);
    };
    EXPECT_NEAR(g.d_centre, at([](Fnn5Membership& m, double d) { m.set_centre(m.centre() + d); }),
                1e-6);
    EXPECT_NEAR(g.d_sigma, at([](Fnn5Membership& m, double d) { m.set_sigma(m.sigma() + d); }),
                1e-6);
    EXPECT_NEAR(g.d_zeta, at([](Fnn5Membership& m, double d) { m.set_zeta(m.zeta() + d); }), 1e-6);
    for (int k = 0; k < base.component_count(); ++k) {
      EXPECT_NEAR(g.d_weights[static_cast<std::size_t>(k)],
                  at([k](Fnn5Membership& m, double d) {
                    m.weights()[static_cast<std::size_t>(k)] += d;
                  }),
                  1e-6)
          << "weight " << k << " at x = " << x;
    }
  }
}

TEST(Fnn5Membership, NormalisedFormIsExactlyMinMaxScaledAndItsGradientMatchesCentralDifference) {
  std::mt19937 rng(17);
  Fnn5Membership base = random_term(rng, 9);
  Fnn5Membership expansion = base;
  (void)expansion.normalise(Fnn5Normalisation::kMinMax);
  base.set_form(Fnn5Form::kNormalised);
  for (double x = base.lower(); x <= base.upper(); x += 0.01) {
    EXPECT_NEAR(base.value(x), expansion.value(x), 1e-9) << "x = " << x;
  }
  const double h = 1e-6;
  Fnn5Gradient g;
  for (double x = base.lower() + 0.013; x < base.upper(); x += 0.17) {
    base.gradient(x, g);
    auto at = [&](auto&& mutate) {
      Fnn5Membership plus = base;
      Fnn5Membership minus = base;
      mutate(plus, h);
      mutate(minus, -h);
      return (plus.value(x) - minus.value(x)) / (2.0 * h);
    };
    EXPECT_NEAR(g.d_centre, at([](Fnn5Membership& m, double d) { m.set_centre(m.centre() + d); }), 1e-6);
    EXPECT_NEAR(g.d_sigma, at([](Fnn5Membership& m, double d) { m.set_sigma(m.sigma() + d); }), 1e-6);
    EXPECT_EQ(g.d_zeta, 0.0);
    for (int k = 0; k < base.component_count(); ++k) {
      EXPECT_NEAR(g.d_weights[static_cast<std::size_t>(k)],
                  at([k](Fnn5Membership& m, double d) { m.weights()[static_cast<std::size_t>(k)] += d; }),
                  1e-6)
          << "weight " << k << " at x = " << x;
    }
    const double fd = central([&](double v) { return base.value(v); }, x, 1e-6);
    EXPECT_NEAR(base.derivative(x), fd, 1e-6 * (1.0 + std::abs(fd)));
  }
}

TEST(Fnn5Membership, OutsideItsIntervalTheValueIsClampedAndHasNoGradient) {
  const std::array<double, 3> w{0.0, 0.0, 0.0};
  const Fnn5Membership negative(0.0, 1.0, 0.6, w, -0.3);  // tails go to zeta = -0.3
  EXPECT_EQ(negative.value(5.0), 0.0);
  EXPECT_EQ(negative.derivative(5.0), 0.0);
  Fnn5Gradient g;
  negative.gradient(5.0, g);
  EXPECT_EQ(g.d_zeta, 0.0);
  const Fnn5Membership inside(0.0, 1.0, 0.6, w, 0.25);  // a valid value is not clamped
  EXPECT_EQ(inside.value(5.0), 0.25);
}

TEST(Fnn5Membership, RejectsBadShapeWithAMessageNamingTheParameter) {
  try {
    const Fnn5Membership bad(0.0, -1.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigma = -1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Fnn5Membership(0.0, 1.0, 1), std::invalid_argument);
  EXPECT_THROW(Fnn5Membership(0.0, 1.0, Fnn5Membership::kMaxComponents + 1), std::invalid_argument);
  EXPECT_THROW(Fnn5Membership(0.0, 1.0, 9, 0.0), std::invalid_argument);
  const std::array<double, 3> nan_w{0.0, std::nan(""), 0.0};
  EXPECT_THROW(Fnn5Membership(0.0, 1.0, 0.6, nan_w, 0.0), std::invalid_argument);
}

// Example 1 of the paper: 17 Gaussians (sigma_i 1.2) learn exp(-x^2 / 4) on
// [-4, 4] by back-propagation, rate 0.1, 200 epochs. Paper: MSE 9.7e-7.
TEST(Fnn5Membership, Example1BackPropagationReachesThePapersError) {
  std::array<double, 17> zero{};
  Fnn5Membership term(0.0, 2.0, 0.6, zero, 0.0);
  constexpr int kPoints = 81;  // step 0.1 over [-4, 4]
  auto target = [](double x) { return std::exp(-x * x / 4.0); };
  Fnn5Gradient g;
  for (int epoch = 0; epoch < 200; ++epoch) {
    for (int p = 0; p < kPoints; ++p) {
      const double x = -4.0 + 8.0 * p / (kPoints - 1);
      const double e = target(x) - term.value(x);
      term.gradient(x, g);
      for (int k = 0; k < 17; ++k) {
        term.weights()[static_cast<std::size_t>(k)] += 0.1 * e * g.d_weights[static_cast<std::size_t>(k)];
      }
    }
  }
  double mse = 0.0;
  for (int p = 0; p < kPoints; ++p) {
    const double x = -4.0 + 8.0 * p / (kPoints - 1);
    mse += std::pow(target(x) - term.value(x), 2) / kPoints;
  }
  EXPECT_LT(mse, 9.7e-7);
}

}  // namespace cncfnn::core
