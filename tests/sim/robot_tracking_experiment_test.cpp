#include "sim/robot_tracking_experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cncfnn::sim {
namespace {

// Short versions of the tool's 60 s runs: the four cases stay finite and
// bounded, and the closed loop does not depend on the RK4 step.

RobotExperimentConfig smoke(core::RobustAdaptationLaw law, RobotInitialisation init) {
  RobotExperimentConfig c;
  c.law = law;
  c.init = init;
  c.duration_s = 5.0;
  return c;
}

TEST(RobotTrackingExperiment, AllFourCasesStayFiniteAndBoundedOverFiveSeconds) {
  for (auto law : {core::RobustAdaptationLaw::kGradient, core::RobustAdaptationLaw::kRobust}) {
    for (auto init : {RobotInitialisation::kNominalModel, RobotInitialisation::kRandom}) {
      const auto r = run_robot_experiment(smoke(law, init));
      EXPECT_TRUE(r.finite);
      EXPECT_LT(r.max_abs_state, 50.0);
      EXPECT_LT(r.residual_max_rad.maxCoeff(), 0.5);
      EXPECT_EQ(r.rejected_updates, 0);
      // Parameters stay in their sets (radius + boundary layer).
      const auto c = smoke(law, init);
      EXPECT_LE(r.max_omega_norm, std::sqrt(2.0) * (c.omega_max + c.boundary_layer));
      EXPECT_LE(r.max_abs_vartheta, c.vartheta_max + c.boundary_layer);
    }
  }
}

TEST(RobotTrackingExperiment, NominalInitialisationTracksFromTheFarInitialState) {
  const auto r = run_robot_experiment(smoke(core::RobustAdaptationLaw::kRobust, RobotInitialisation::kNominalModel));
  // Starts 1.5 rad and 2.2 rad away; the last 4 s must be well inside 0.05 rad.
  EXPECT_LT(r.residual_max_rad.maxCoeff(), 0.05);
  EXPECT_GT(r.rms_error_rad.maxCoeff(), 0.05);  // the start was far away
}

TEST(RobotTrackingExperiment, ClosedLoopDoesNotDependOnTheRk4Step) {
  auto c = smoke(core::RobustAdaptationLaw::kRobust, RobotInitialisation::kNominalModel);
  c.duration_s = 3.0;
  const auto one = run_robot_experiment(c);
  c.rk4_substeps = 4;
  const auto four = run_robot_experiment(c);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(one.rms_error_rad(j), four.rms_error_rad(j), 1e-6 * one.rms_error_rad(j));
    EXPECT_NEAR(one.residual_rms_rad(j), four.residual_rms_rad(j), 1e-4 * one.residual_rms_rad(j));
  }
}

TEST(RobotTrackingExperiment, NominalFitApproachesTheNominalModelAsTheRidgeShrinks) {
  // 32 trajectory points, 81 (82) weights: the ridge trades fit for weight size.
  double last_f = std::numeric_limits<double>::infinity();
  double last_norm = 0.0;
  for (double ridge : {1e-1, 1e-3, 1e-5}) {
    RobotExperimentConfig c;
    c.fit_ridge = ridge;
    RobotExperimentResult r;
    core::RobustNeuroFuzzyController ctl(make_robot_controller_config(c));
    const auto p = make_robot_initial_parameters(c, ctl, &r);
    EXPECT_LT(r.fit_rms_f, last_f) << "ridge " << ridge;
    EXPECT_GT(p.weights.norm(), last_norm) << "ridge " << ridge;
    last_f = r.fit_rms_f;
    last_norm = p.weights.norm();
    // G^0 = M^-1 (0.05-0.2) is smooth and well fitted at every ridge here.
    EXPECT_LT(r.fit_rms_g, 0.01) << "ridge " << ridge;
  }
}

TEST(RobotTrackingExperiment, FixedTsCreditCannotFitTheSmallDiagonalGain) {
  // Eq. (8) read literally holds omega_ii^(N+1) = 1; the robot's g_ii is about
  // 0.06-0.19 and the narrow rules cannot cancel the 1: the fit of G^ fails.
  RobotExperimentConfig c;
  c.fixed_ts_credit = true;
  RobotExperimentResult r;
  core::RobustNeuroFuzzyController ctl(make_robot_controller_config(c));
  const auto p = make_robot_initial_parameters(c, ctl, &r);
  EXPECT_EQ(p.weights(ctl.ts_credit_index(0), 0), 1.0);
  EXPECT_EQ(p.weights(ctl.ts_credit_index(1), 1), 1.0);
  EXPECT_GT(r.fit_rms_g, 0.1);
}

}  // namespace
}  // namespace cncfnn::sim
