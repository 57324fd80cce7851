#include "core/consequent_membership.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace cncfnn::core {
namespace {

// Centroid of {u : B~(u) >= level} by midpoint-rule integration on a grid
// wide enough to hold the cut: the definition (6), without the closed form.
double numeric_cut_centroid(const ConsequentShape& b, double omega, double level) {
  const double reach = std::max(b.left_spread, b.right_spread) / omega * std::sqrt(1.0 / level - 1.0);
  const double lo = b.centre - 1.5 * reach - 1.0;
  const double hi = b.centre + 1.5 * reach + 1.0;
  const int n = 400000;
  const double du = (hi - lo) / n;
  double mass = 0.0;
  double moment = 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = lo + (k + 0.5) * du;
    if (reshaped_membership(b, omega, u) >= level) {
      mass += du;
      moment += u * du;
    }
  }
  return moment / mass;
}

struct CentroidCase {
  ConsequentShape b;
  double omega;
  double level;
};

TEST(ConsequentMembership, Eq7CentroidMatchesNumericIntegrationOfTheReshapedMf) {
  const std::vector<CentroidCase> cases = {
      {{0.0, 1.0, 1.0}, 1.0, 0.5},  {{2.0, 3.0, 1.0}, 1.0, 0.3},  {{-1.0, 0.5, 2.5}, 2.0, 0.1},
      {{5.0, 2.0, 0.2}, 0.5, 0.8},  {{0.3, 1.2, 0.7}, 1.7, 0.02}, {{-4.0, 0.1, 4.0}, 1.0, 0.95},
  };
  for (const auto& c : cases) {
    const double width = alpha_cut_right(c.b, c.omega, c.level) - alpha_cut_left(c.b, c.omega, c.level);
    const double numeric = numeric_cut_centroid(c.b, c.omega, c.level);
    EXPECT_NEAR(alpha_cut_centroid(c.b, c.omega, c.level), numeric, 1e-4 * width + 1e-9)
        << "c " << c.b.centre << " aL " << c.b.left_spread << " aR " << c.b.right_spread << " omega "
        << c.omega << " A " << c.level;
  }
}

TEST(ConsequentMembership, CutEndsA2A3LieOnTheMembershipFunctionAtHeightA) {
  const ConsequentShape b{1.5, 2.0, 0.7};
  for (double omega : {0.4, 1.0, 3.0}) {
    for (double level : {0.05, 0.4, 0.9}) {
      const double up = alpha_cut_left(b, omega, level);
      const double uq = alpha_cut_right(b, omega, level);
      EXPECT_LE(up, b.centre);
      EXPECT_GE(uq, b.centre);
      EXPECT_NEAR(reshaped_membership(b, omega, up), level, 1e-12);
      EXPECT_NEAR(reshaped_membership(b, omega, uq), level, 1e-12);
      // (A.4): the centroid of a segment is its midpoint.
      EXPECT_NEAR(alpha_cut_centroid(b, omega, level), 0.5 * (up + uq), 1e-12);
    }
  }
}

TEST(ConsequentMembership, EqualSpreadsGiveTheCentreAndFullMatchGivesTheCentre) {
  EXPECT_DOUBLE_EQ(alpha_cut_centroid({3.0, 1.2, 1.2}, 0.7, 0.2), 3.0);
  EXPECT_DOUBLE_EQ(alpha_cut_centroid({3.0, 5.0, 0.1}, 0.7, 1.0), 3.0);
}

TEST(ConsequentMembership, CreditWeightAboveOneNarrowsTheFunction) {
  const ConsequentShape b{0.0, 1.0, 1.0};
  EXPECT_LT(reshaped_membership(b, 2.0, 0.5), reshaped_membership(b, 1.0, 0.5));
  EXPECT_DOUBLE_EQ(reshaped_membership(b, 1.0, 1.0), 0.5);  // eq. (3) at one spread
}

TEST(ConsequentMembership, SpreadBasisIsASqrtOfOneOverAMinusOne) {
  for (double a : {1e-6, 0.01, 0.3, 0.5, 0.99}) {
    EXPECT_NEAR(spread_basis(a), a * std::sqrt(1.0 / a - 1.0), 1e-15);
  }
  EXPECT_EQ(spread_basis(0.0), 0.0);
  EXPECT_EQ(spread_basis(1.0), 0.0);
  EXPECT_DOUBLE_EQ(spread_basis(0.5), 0.5);  // its maximum
}

}  // namespace
}  // namespace cncfnn::core
