#include "core/robust_neuro_fuzzy_controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/consequent_membership.hpp"
#include "core/feed_controller.hpp"
#include "core/riccati_lyapunov.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cncfnn::core {
namespace {

// Two outputs with relative degrees 2 and 1 (n = 3), 2 terms per state (8 rules):
// small enough to check by hand, general enough to exercise the block layout.
RobustNfcConfig small_config(RobustAdaptationLaw law) {
  RobustNfcConfig c;
  c.relative_degree = Eigen::Vector2i(2, 1);
  make_grid_rules(Eigen::Vector2d(-1.0, 1.0), 0.8, 3, c.rule_centres, c.rule_curvatures);
  c.alpha = {Eigen::Vector2d(4.0, 4.0), Eigen::VectorXd::Constant(1, 3.0)};
  c.law = law;
  c.q = {Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1)};
  c.rho = 2.0;
  c.theta_rate = Eigen::Vector2d(5.0, 4.0);
  c.omega_rate = Eigen::Matrix2d::Constant(0.5);
  c.vartheta_rate = Eigen::Vector2d(3.0, 2.0);
  c.sigma_theta = 0.01;
  c.sigma_vartheta = 0.02;
  c.tanh_width = 0.05;
  c.dead_zone = 0.0;
  c.theta_max = 50.0;
  c.omega_max = 20.0;
  c.vartheta_max = 10.0;
  c.boundary_layer = 0.5;
  c.input_limit = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  return c;
}

// Parameters whose G^ is diagonally dominant (well away from singular).
RobustNfcParameters plausible_parameters(const RobustNeuroFuzzyController& ctl, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const Eigen::Index rules = ctl.num_rules();
  RobustNfcParameters p;
  p.weights = Eigen::MatrixXd::Zero(ctl.num_weights(), 2);
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index k = 0; k < ctl.num_weights(); ++k) {
      p.weights(k, i) = 0.3 * d(rng);
    }
    // Bias weight of omega_ii: G^_ii about 2, G^_ij about 0.5.
    p.weights(rules + i * (rules + 1) + rules, i) = 2.0;
    p.weights(rules + (1 - i) * (rules + 1) + rules, i) = 0.5;
  }
  p.vartheta = Eigen::Vector2d(0.4, 0.7);
  return p;
}

Eigen::VectorXd reference_at(double t) {
  // [y1d, y1d', y1d''; y2d, y2d'] for r = (2, 1).
  Eigen::VectorXd r(5);
  r << std::sin(t), std::cos(t), -std::sin(t), 0.5 * std::cos(2 * t), -std::sin(2 * t);
  return r;
}

TEST(RobustNfc, TanhBoundOfClaim1HoldsWithKappa02785) {
  // 0 <= |r| - r tanh(r / eps) <= kappa eps, kappa = e^-(kappa + 1).
  const double kappa = 0.2785;
  EXPECT_NEAR(kappa, std::exp(-(kappa + 1.0)), 1e-4);
  for (double eps : {1e-3, 0.005, 1.0, 30.0}) {
    double worst = 0.0;
    for (int k = -200000; k <= 200000; ++k) {
      const double r = eps * k * 1e-4;  // r in [-20 eps, 20 eps]
      const double gap = std::abs(r) - r * std::tanh(r / eps);
      EXPECT_GE(gap, 0.0);
      worst = std::max(worst, gap);
    }
    EXPECT_LE(worst, kappa * eps);
    EXPECT_GT(worst, 0.2784 * eps);  // the bound is tight
  }
}

TEST(RobustNfc, PIsTheSolutionOfTheChosenLawsEquation) {
  const RobustNeuroFuzzyController robust(small_config(RobustAdaptationLaw::kRobust));
  const RobustNeuroFuzzyController gradient(small_config(RobustAdaptationLaw::kGradient));
  const auto c = small_config(RobustAdaptationLaw::kGradient);
  for (Eigen::Index i = 0; i < 2; ++i) {
    const Eigen::MatrixXd a = error_dynamics_matrix(c.alpha[static_cast<std::size_t>(i)]);
    const Eigen::MatrixXd& q = c.q[static_cast<std::size_t>(i)];
    EXPECT_LT(lyapunov_residual(a, robust.p_matrix(i), q), 1e-12);
    const Eigen::Index r = a.rows();
    Eigen::MatrixXd s = Eigen::MatrixXd::Zero(r, r);
    s(r - 1, r - 1) = 1.0 / (c.rho * c.rho);
    EXPECT_LT(riccati_residual(a, s, q, gradient.p_matrix(i)), 1e-10);
  }
}

TEST(RobustNfc, InfeasibleRhoIsRejectedAtConstructionWithTheEquationNamed) {
  auto c = small_config(RobustAdaptationLaw::kGradient);
  c.rho = 0.01;
  try {
    RobustNeuroFuzzyController ctl(c);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Riccati-like equation (25)"), std::string::npos) << e.what();
  }
}

TEST(RobustNfc, BadConfigurationNamesTheField) {
  auto c = small_config(RobustAdaptationLaw::kRobust);
  c.alpha[0] = Eigen::Vector2d(-1.0, 2.0);
  try {
    RobustNeuroFuzzyController ctl(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("alpha[0] must give a Hurwitz polynomial"), std::string::npos)
        << e.what();
  }
  c = small_config(RobustAdaptationLaw::kRobust);
  c.rule_curvatures(3, 1) = 0.0;
  EXPECT_THROW(RobustNeuroFuzzyController ctl(c), std::invalid_argument);
  c = small_config(RobustAdaptationLaw::kRobust);
  c.tanh_width = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RobustNeuroFuzzyController ctl(c), std::invalid_argument);
}

TEST(RobustNfc, ExactModelGivesExactDecouplingAndZeroInteraction) {
  // A plant the rule base represents exactly: f = theta*^T f_theta, G = omega*^T g_omega.
  // With the controller at theta*, omega* and a_LR = 0 every output obeys its own
  // error equation y_i^(r_i) = y_di^(r_i) - alpha_i^T e_i, whatever the other errors.
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kGradient));
  const RobustNfcParameters star = plausible_parameters(ctl, 3);
  ctl.set_parameters(star);
  RobustNeuroFuzzyController plant_model(small_config(RobustAdaptationLaw::kGradient));
  plant_model.set_parameters(star);
  const auto& c = ctl.config();
  Eigen::VectorXd u(2);
  Eigen::VectorXd f(2);
  Eigen::MatrixXd g(2, 2);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd ref = reference_at(0.3 * trial);
    Eigen::VectorXd x(3);
    x << d(rng), d(rng), d(rng);
    (void)ctl.step(x, ref, 0.0, false, u);
    plant_model.estimate_model(x, f, g);
    const Eigen::VectorXd y_r = f + g * u;  // y1'' and y2' of the plant
    const double e1 = x(0) - ref(0);
    const double e1d = x(1) - ref(1);
    const double e2 = x(2) - ref(3);
    EXPECT_NEAR(y_r(0), ref(2) - c.alpha[0](0) * e1 - c.alpha[0](1) * e1d, 1e-10);
    EXPECT_NEAR(y_r(1), ref(4) - c.alpha[1](0) * e2, 1e-10);
  }
}

TEST(RobustNfc, DecouplingMatrixEqualsEq15AndReproducesTheResolvedLaw18) {
  Eigen::Matrix3d g_hat;
  g_hat << 2.0, 0.4, -0.3, 0.5, 1.5, 0.2, 0.1, -0.6, 3.0;
  Eigen::Matrix3d c_hat = g_hat;
  c_hat.diagonal().setZero();
  const Eigen::Matrix3d d_hat = g_hat.diagonal().asDiagonal();
  const Eigen::Matrix3d m_printed = -(Eigen::Matrix3d::Identity() + c_hat.inverse() * d_hat).inverse();
  const Eigen::MatrixXd m_hat = decoupling_matrix(g_hat);
  EXPECT_TRUE(m_hat.isApprox(m_printed, 1e-12));
  const Eigen::Vector3d v(1.0, -2.0, 0.5);
  const Eigen::Vector3d u0 = d_hat.inverse() * v;  // eq. (10)
  const Eigen::Vector3d u = u0 + m_hat * u0;         // eq. (14)
  EXPECT_TRUE(u.isApprox(g_hat.inverse() * v, 1e-12));  // eq. (18)
  // m = 1: C^ = 0 is not invertible, but M^ = 0 is still defined.
  EXPECT_EQ(decoupling_matrix(Eigen::MatrixXd::Constant(1, 1, 2.0))(0, 0), 0.0);
}

TEST(RobustNfc, SingleOutputControlEqualsCentreAverageOfShiftedCentroids) {
  // m = 1, r = 1: G^ = D^ and u = eq. (8) with c~ from eq. (7) when
  // theta^j = omega^j c^j, the TS rule has omega = 1 and a_L - a_R = 2 a_LR.
  RobustNfcConfig c;
  c.relative_degree = Eigen::VectorXi::Constant(1, 1);
  make_grid_rules(Eigen::Vector3d(-1.0, 0.0, 1.0), 0.5, 1, c.rule_centres, c.rule_curvatures);
  c.alpha = {Eigen::VectorXd::Constant(1, 2.0)};
  c.law = RobustAdaptationLaw::kRobust;
  c.q = {Eigen::MatrixXd::Identity(1, 1)};
  c.theta_rate = Eigen::VectorXd::Constant(1, 1.0);
  c.omega_rate = Eigen::MatrixXd::Constant(1, 1, 1.0);
  c.vartheta_rate = Eigen::VectorXd::Constant(1, 1.0);
  c.input_limit = Eigen::VectorXd::Constant(1, 1e9);
  RobustNeuroFuzzyController ctl(c);
  const Eigen::Vector3d centres(-2.0, 0.5, 3.0);
  const Eigen::Vector3d omega(0.7, 1.3, 2.0);
  RobustNfcParameters p;
  p.weights = Eigen::MatrixXd::Zero(ctl.num_weights(), 1);
  p.weights.col(0).head(3) = omega.cwiseProduct(centres);
  p.weights.col(0).segment(3, 3) = omega;
  p.weights(6, 0) = 1.0;
  p.vartheta = Eigen::VectorXd::Constant(1, 0.8);
  ctl.set_parameters(p);
  Eigen::VectorXd u(1);
  const Eigen::Vector2d ref(0.2, -0.4);  // [y_d, y_d']
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.35);
  (void)ctl.step(x, ref, 0.0, false, u);
  const double a_lr = ctl.spread_difference()(0);
  ASSERT_NE(a_lr, 0.0);
  const double c_prime = ref(1) - 2.0 * (x(0) - ref(0));
  double num = c_prime;  // rule N+1: omega = 1, A = 1, c~ = c'
  double den = 1.0;
  for (int j = 0; j < 3; ++j) {
    const double a = ctl.activations()(j);
    const ConsequentShape b{centres(j), 1.0 + a_lr, 1.0 - a_lr};
    num += omega(j) * a * alpha_cut_centroid(b, omega(j), a);
    den += omega(j) * a;
  }
  EXPECT_NEAR(u(0), num / den, 1e-12);
}

TEST(RobustNfc, GradientStepInsideTheSetIsTheLawOfEq23) {
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kGradient));
  ctl.set_parameters(plausible_parameters(ctl, 5));
  const RobustNfcParameters before = ctl.parameters();
  const Eigen::VectorXd ref = reference_at(0.4);
  Eigen::VectorXd x(3);
  x << 0.5, -0.2, 0.9;
  Eigen::VectorXd u(2);
  const double dt = 1e-3;
  (void)ctl.step(x, ref, dt, true, u);
  const Eigen::Index rules = ctl.num_rules();
  Eigen::VectorXd w(ctl.num_weights());
  w.head(rules) = -ctl.activations();
  Eigen::VectorXd g_basis(rules + 1);
  g_basis << ctl.activations(), 1.0;
  w.segment(rules, rules + 1) = g_basis * u(0);
  w.segment(2 * rules + 1, rules + 1) = g_basis * u(1);
  const auto& c = ctl.config();
  for (Eigen::Index i = 0; i < 2; ++i) {
    Eigen::VectorXd rate(ctl.num_weights());
    rate.head(rules).setConstant(c.theta_rate(i));
    rate.segment(rules, rules + 1).setConstant(c.omega_rate(i, 0));
    rate.segment(2 * rules + 1, rules + 1).setConstant(c.omega_rate(i, 1));
    const Eigen::VectorXd expected =
        before.weights.col(i) + dt * rate.cwiseProduct(w) * ctl.weighted_error()(i);
    EXPECT_TRUE(ctl.parameters().weights.col(i).isApprox(expected, 1e-13)) << "output " << i;
  }
  EXPECT_EQ(ctl.parameters().vartheta, before.vartheta);  // a_LR = 0: vartheta unused
}

TEST(RobustNfc, RobustStepIsTheLawOfEqs27To31) {
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kRobust));
  RobustNfcParameters start = plausible_parameters(ctl, 6);
  ctl.set_parameters(start);
  // Move away from the sigma-modification centre with one frozen-free step first.
  const Eigen::VectorXd ref = reference_at(1.1);
  Eigen::VectorXd x(3);
  x << -0.4, 0.6, 0.1;
  Eigen::VectorXd u(2);
  (void)ctl.step(x, ref, 0.05, true, u);
  const RobustNfcParameters before = ctl.parameters();
  const double dt = 1e-3;
  const auto res = ctl.step(x, ref, dt, true, u);
  const auto& c = ctl.config();
  const double f_lr = res.spread_basis_sum;
  for (Eigen::Index i = 0; i < 2; ++i) {
    const double s = ctl.weighted_error()(i);
    EXPECT_NEAR(ctl.spread_difference()(i), before.vartheta(i) * std::tanh(s * f_lr / c.tanh_width), 1e-14);
    const double w_prime = f_lr * std::tanh(s * f_lr / c.tanh_width);
    const double expected =
        before.vartheta(i) +
        dt * c.vartheta_rate(i) * (w_prime * s - c.sigma_vartheta * (before.vartheta(i) - start.vartheta(i)));
    EXPECT_NEAR(ctl.parameters().vartheta(i), expected, 1e-14);
    // theta block: gradient minus sigma_1 (theta - theta_0).
    const Eigen::Index rules = ctl.num_rules();
    const Eigen::VectorXd theta_expected =
        before.weights.col(i).head(rules) +
        dt * c.theta_rate(i) *
            (-ctl.activations() * s - c.sigma_theta * (before.weights.col(i).head(rules) - start.weights.col(i).head(rules)));
    EXPECT_TRUE(ctl.parameters().weights.col(i).head(rules).isApprox(theta_expected, 1e-13));
  }
}

TEST(RobustNfc, ProjectionKeepsEveryParameterBlockInsideItsSet) {
  for (auto law : {RobustAdaptationLaw::kGradient, RobustAdaptationLaw::kRobust}) {
    auto c = small_config(law);
    c.theta_rate = Eigen::Vector2d::Constant(5e3);  // fast enough to reach the bounds
    c.omega_rate = Eigen::Matrix2d::Constant(5e2);
    c.vartheta_rate = Eigen::Vector2d::Constant(5e3);
    c.sigma_theta = 0.0;
    c.sigma_vartheta = 0.0;
    RobustNeuroFuzzyController ctl(c);
    ctl.set_parameters(plausible_parameters(ctl, 8));
    Eigen::VectorXd u(2);
    Eigen::VectorXd x(3);
    bool projected = false;
    const Eigen::Index rules = ctl.num_rules();
    for (int k = 0; k < 20000; ++k) {
      const double t = 1e-3 * k;
      x << 1.0 + std::sin(3 * t), 2.0, -1.0;  // a persistent, large error
      const auto res = ctl.step(x, reference_at(t), 1e-3, true, u);
      projected = projected || (res.flags & kRobustNfcFlagProjectionActive) != 0;
      for (Eigen::Index i = 0; i < 2; ++i) {
        const auto col = ctl.parameters().weights.col(i);
        ASSERT_LE(col.head(rules).norm(), c.theta_max + c.boundary_layer + 1e-9);
        ASSERT_LE(col.segment(rules, rules + 1).norm(), c.omega_max + c.boundary_layer + 1e-9);
        ASSERT_LE(col.segment(2 * rules + 1, rules + 1).norm(), c.omega_max + c.boundary_layer + 1e-9);
        ASSERT_LE(std::abs(ctl.parameters().vartheta(i)), c.vartheta_max + c.boundary_layer + 1e-9);
      }
    }
    EXPECT_TRUE(projected) << "the test never reached the boundary layer";
  }
}

TEST(RobustNfc, FixedTsCreditHoldsTheAlwaysFiredRulesWeightAtOne) {
  auto c = small_config(RobustAdaptationLaw::kRobust);
  c.fixed_ts_credit = true;
  RobustNeuroFuzzyController ctl(c);
  ctl.set_parameters(plausible_parameters(ctl, 17));  // those have 2.0 there
  EXPECT_EQ(ctl.parameters().weights(ctl.ts_credit_index(0), 0), 1.0);
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 0.9, -0.3, 0.4;
  for (int k = 0; k < 100; ++k) {
    (void)ctl.step(x, reference_at(0.01 * k), 1e-2, true, u);
  }
  EXPECT_EQ(ctl.parameters().weights(ctl.ts_credit_index(0), 0), 1.0);
  EXPECT_EQ(ctl.parameters().weights(ctl.ts_credit_index(1), 1), 1.0);
  // The off-diagonal TS weight keeps adapting.
  const Eigen::Index n = ctl.num_rules();
  EXPECT_NE(ctl.parameters().weights(n + (n + 1) + n, 0), 0.5);
}

TEST(RobustNfc, GridRulesEnumerateEveryTermCombinationFirstStateSlowest) {
  Eigen::MatrixXd centres;
  Eigen::MatrixXd curvatures;
  make_grid_rules(Eigen::Vector3d(-1.8, 0.0, 1.8), 0.25, 4, centres, curvatures);
  ASSERT_EQ(centres.rows(), 81);
  EXPECT_EQ(centres.row(0), Eigen::RowVector4d(-1.8, -1.8, -1.8, -1.8));
  EXPECT_EQ(centres.row(1), Eigen::RowVector4d(-1.8, -1.8, -1.8, 0.0));
  EXPECT_EQ(centres.row(27), Eigen::RowVector4d(0.0, -1.8, -1.8, -1.8));
  EXPECT_EQ(centres.row(80), Eigen::RowVector4d(1.8, 1.8, 1.8, 1.8));
  EXPECT_TRUE((curvatures.array() == 0.25).all());
  // exp(-(x - m)^2 / 0.25) is the paper's exp(-4 (x - m)^2).
  EXPECT_DOUBLE_EQ(std::exp(-(0.5 - 1.8) * (0.5 - 1.8) / 0.25), std::exp(-4.0 * (0.5 - 1.8) * (0.5 - 1.8)));
}

TEST(RobustNfc, LeastSquaresFitEqualsThePrimalRidgeSolution) {
  // The fit uses the dual form Phi^T (Phi Phi^T + l I)^-1 y; it must equal
  // the primal (Phi^T Phi + l I)^-1 Phi^T y, and G^, f^ must match the samples
  // where the ridge is negligible and the samples are few.
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kRobust));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> d(-1.5, 1.5);
  std::vector<Eigen::VectorXd> xs;
  std::vector<Eigen::VectorXd> fs;
  std::vector<Eigen::MatrixXd> gs;
  for (int k = 0; k < 5; ++k) {
    xs.emplace_back(Eigen::Vector3d(d(rng), d(rng), d(rng)));
    fs.emplace_back(Eigen::Vector2d(d(rng), d(rng)));
    gs.emplace_back(Eigen::Matrix2d::Random());
  }
  const double ridge = 1e-3;
  const RobustNfcParameters p = fit_parameters_least_squares(ctl, xs, fs, gs, ridge);
  const Eigen::Index rules = ctl.num_rules();
  Eigen::MatrixXd phi(5, rules);
  Eigen::VectorXd y(5);
  for (int k = 0; k < 5; ++k) {
    for (Eigen::Index j = 0; j < rules; ++j) {
      phi(k, j) = -std::exp(-((xs[k].transpose() - ctl.config().rule_centres.row(j)).array().square() /
                              ctl.config().rule_curvatures.row(j).array()).sum());
    }
    y(k) = fs[k](1);
  }
  const Eigen::VectorXd primal =
      (phi.transpose() * phi + ridge * Eigen::MatrixXd::Identity(rules, rules)).ldlt().solve(phi.transpose() * y);
  EXPECT_TRUE(p.weights.col(1).head(rules).isApprox(primal, 1e-8));
  RobustNeuroFuzzyController probe(ctl.config());
  probe.set_parameters(fit_parameters_least_squares(ctl, xs, fs, gs, 1e-12));
  Eigen::VectorXd f(2);
  Eigen::MatrixXd g(2, 2);
  for (int k = 0; k < 5; ++k) {
    probe.estimate_model(xs[k], f, g);
    EXPECT_TRUE(f.isApprox(fs[k], 1e-6));
    EXPECT_TRUE(g.isApprox(gs[k], 1e-6));
  }
}

TEST(RobustNfc, DeadZoneStopsAdaptation) {
  auto c = small_config(RobustAdaptationLaw::kRobust);
  c.dead_zone = 1e3;
  RobustNeuroFuzzyController ctl(c);
  ctl.set_parameters(plausible_parameters(ctl, 9));
  const RobustNfcParameters before = ctl.parameters();
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 0.3, 0.1, -0.2;
  const auto res = ctl.step(x, reference_at(0.0), 1e-3, true, u);
  EXPECT_NE(res.flags & kRobustNfcFlagDeadZone, 0u);
  EXPECT_EQ(ctl.parameters().weights, before.weights);
}

TEST(RobustNfc, NonFiniteInputHoldsTheLastInputAndFreezesParameters) {
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kRobust));
  ctl.set_parameters(plausible_parameters(ctl, 10));
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 0.3, 0.1, -0.2;
  (void)ctl.step(x, reference_at(0.0), 1e-3, true, u);
  const Eigen::VectorXd held = u;
  const RobustNfcParameters before = ctl.parameters();
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    x(1) = bad;
    const auto res = ctl.step(x, reference_at(0.001), 1e-3, true, u);
    EXPECT_NE(res.flags & kControllerFlagBadInput, 0u);
    EXPECT_EQ(u, held);
    EXPECT_EQ(ctl.parameters().weights, before.weights);
  }
  x(1) = 0.1;
  const auto res = ctl.step(x, reference_at(0.001), std::numeric_limits<double>::quiet_NaN(), true, u);
  EXPECT_NE(res.flags & kControllerFlagBadInput, 0u);
  EXPECT_EQ(ctl.parameters().weights, before.weights);
}

TEST(RobustNfc, UpdateGivingNonFiniteParametersIsRejected) {
  auto c = small_config(RobustAdaptationLaw::kRobust);
  c.theta_max = 1e308;  // no projection to rescue the step
  c.omega_max = 1e308;
  c.vartheta_max = 1e308;
  RobustNeuroFuzzyController ctl(c);
  ctl.set_parameters(plausible_parameters(ctl, 12));
  const RobustNfcParameters before = ctl.parameters();
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 1.3, 0.1, -0.2;
  const auto res = ctl.step(x, reference_at(0.0), 1e307, true, u);  // dt * rate * grad overflows
  EXPECT_NE(res.flags & kControllerFlagUpdateRejected, 0u);
  EXPECT_EQ(ctl.parameters().weights, before.weights);
  EXPECT_EQ(ctl.parameters().vartheta, before.vartheta);
  EXPECT_TRUE(u.allFinite());
}

TEST(RobustNfc, NearSingularModelGainUsesTheDampedInverse) {
  RobustNeuroFuzzyController ctl(small_config(RobustAdaptationLaw::kGradient));
  RobustNfcParameters p = plausible_parameters(ctl, 13);
  p.weights.bottomRows(2 * (ctl.num_rules() + 1)).setZero();  // G^ = 0
  ctl.set_parameters(p);
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 0.3, 0.1, -0.2;
  const auto res = ctl.step(x, reference_at(0.0), 1e-3, false, u);
  EXPECT_NE(res.flags & kRobustNfcFlagRegularised, 0u);
  EXPECT_TRUE(u.allFinite());
}

TEST(RobustNfc, InputLimitSaturates) {
  auto c = small_config(RobustAdaptationLaw::kGradient);
  c.input_limit = Eigen::Vector2d(1e-3, 1e-3);
  RobustNeuroFuzzyController ctl(c);
  ctl.set_parameters(plausible_parameters(ctl, 14));
  Eigen::VectorXd u(2);
  Eigen::VectorXd x(3);
  x << 1.3, 0.1, -0.2;
  const auto res = ctl.step(x, reference_at(0.0), 1e-3, false, u);
  EXPECT_NE(res.flags & kRobustNfcFlagSaturated, 0u);
  EXPECT_LE(u.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(RobustNfc, StepAllocatesNothing) {
  for (auto law : {RobustAdaptationLaw::kGradient, RobustAdaptationLaw::kRobust}) {
    RobustNeuroFuzzyController ctl(small_config(law));
    ctl.set_parameters(plausible_parameters(ctl, 15));
    Eigen::VectorXd u(2);
    Eigen::VectorXd x(3);
    Eigen::VectorXd ref(5);
    x << 0.3, 0.1, -0.2;
    test::arm_allocation_counter();
    for (int k = 0; k < 1000; ++k) {
      ref << std::sin(1e-3 * k), std::cos(1e-3 * k), 0.0, 0.0, 0.0;
      (void)ctl.step(x, ref, 1e-3, true, u);
    }
    EXPECT_EQ(test::disarm_allocation_counter(), 0u);
  }
}

TEST(RobustNfc, RobustLawClosedLoopOnAnExactlyRepresentablePlantConverges) {
  // Plant = the rule base at theta*; controller starts at a perturbed theta.
  // Theorem 2: states and parameters stay bounded and e enters a small set.
  auto c = small_config(RobustAdaptationLaw::kRobust);
  RobustNeuroFuzzyController plant(c);
  const RobustNfcParameters star = plausible_parameters(plant, 16);
  plant.set_parameters(star);
  RobustNeuroFuzzyController ctl(c);
  RobustNfcParameters start = star;
  start.weights.topRows(ctl.num_rules()).array() += 0.5;  // theta off by 0.5 everywhere
  ctl.set_parameters(start);
  Eigen::VectorXd x(3);
  x << 0.8, 0.0, -0.5;
  Eigen::VectorXd u(2);
  Eigen::VectorXd f(2);
  Eigen::MatrixXd g(2, 2);
  const double dt = 1e-3;
  double late_max = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * dt;
    const Eigen::VectorXd ref = reference_at(t);
    (void)ctl.step(x, ref, dt, true, u);
    plant.estimate_model(x, f, g);
    const Eigen::VectorXd y_r = f + g * u;
    x(0) += dt * x(1);
    x(1) += dt * y_r(0);
    x(2) += dt * y_r(1);
    ASSERT_TRUE(x.allFinite());
    if (t > 15.0) {
      late_max = std::max({late_max, std::abs(x(0) - ref(0)), std::abs(x(2) - ref(3))});
    }
  }
  EXPECT_LT(late_max, 0.05);
}

// Largest |e| over the last 5 s of 30 s on the exactly representable plant
// plus a disturbance the rule base cannot represent.
double late_error_with_unmodelled_disturbance(RobustAdaptationLaw law) {
  auto c = small_config(law);
  c.tanh_width = 0.005;  // the paper's eps, sigma and a fast vartheta
  c.sigma_theta = 0.002;
  c.sigma_vartheta = 0.002;
  c.vartheta_rate = Eigen::Vector2d::Constant(10.0);
  c.vartheta_max = 100.0;
  RobustNeuroFuzzyController plant(c);
  RobustNfcParameters star = plausible_parameters(plant, 16);
  star.vartheta.setZero();
  plant.set_parameters(star);
  RobustNeuroFuzzyController ctl(c);
  ctl.set_parameters(star);
  Eigen::VectorXd x(3);
  x << 0.8, 0.0, -0.5;
  Eigen::VectorXd u(2);
  Eigen::VectorXd f(2);
  Eigen::MatrixXd g(2, 2);
  const double dt = 1e-3;
  double late_max = 0.0;
  for (int k = 0; k < 30000; ++k) {
    const double t = k * dt;
    const Eigen::VectorXd ref = reference_at(t);
    (void)ctl.step(x, ref, dt, true, u);
    plant.estimate_model(x, f, g);
    Eigen::VectorXd y_r = f + g * u;
    y_r(0) += 1.5 * std::sin(7.0 * t) + 0.8;
    y_r(1) += std::cos(5.0 * t);
    x(0) += dt * x(1);
    x(1) += dt * y_r(0);
    x(2) += dt * y_r(1);
    if (t > 25.0) {
      late_max = std::max({late_max, std::abs(x(0) - ref(0)), std::abs(x(2) - ref(3))});
    }
  }
  return late_max;
}

TEST(RobustNfc, RobustLawShrinksTheResidualOfAnUnmodelledDisturbance) {
  // The mechanism the paper claims, where b^T P e is of order 0.1-1 (alpha of
  // order 1): the self-tuned a_LR f_LR absorbs what theta cannot represent.
  // Measured: gradient 0.19, robust 0.033.
  const double gradient = late_error_with_unmodelled_disturbance(RobustAdaptationLaw::kGradient);
  const double robust = late_error_with_unmodelled_disturbance(RobustAdaptationLaw::kRobust);
  EXPECT_LT(robust, 0.3 * gradient) << "gradient " << gradient << " robust " << robust;
  EXPECT_LT(robust, 0.06);
}

}  // namespace
}  // namespace cncfnn::core
