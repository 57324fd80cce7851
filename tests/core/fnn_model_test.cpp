// FnnModel::validate: every field is checked, and the message names the field.
#include "core/fnn_model.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <functional>
#include <limits>
#include <string>

#include "core/fnn_feed_controller.hpp"

namespace cncfnn::core {
namespace {

using ::testing::HasSubstr;

FnnModel model_with_covariance() {
  FnnModel m = FnnFeedControllerConfig{}.default_model();
  m.covariance.push_back(Eigen::MatrixXd::Identity(49, 49) * 1e4);
  return m;
}

void expect_rejected(const std::function<void(FnnModel&)>& damage, const std::string& message) {
  FnnModel m = model_with_covariance();
  ASSERT_NO_THROW(m.validate());
  damage(m);
  try {
    m.validate();
    ADD_FAILURE() << "accepted; expected: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr(message));
  }
}

TEST(FnnModelValidate, NonFiniteValuesAreRejectedInEveryFieldNamingIt) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  expect_rejected([](FnnModel& m) { m.params.wa(1) = kNan; }, "model params.wa(1) = nan: must be finite");
  expect_rejected([](FnnModel& m) { m.params.centre(0, 3) = kInf; }, "model params.centre(0, 3) = inf");
  expect_rejected([](FnnModel& m) { m.params.sigma(1, 6) = kNan; }, "model params.sigma(1, 6) = nan");
  expect_rejected([](FnnModel& m) { m.params.wf(0) = -kInf; }, "model params.wf(0) = -inf");
  expect_rejected([](FnnModel& m) { m.params.we(0, 48) = kNan; }, "model params.we(0, 48) = nan");
  expect_rejected([](FnnModel& m) { m.we_initial(0, 5) = kNan; }, "model we_initial(0, 5) = nan");
  expect_rejected([](FnnModel& m) { m.covariance[0](2, 7) = kInf; }, "model covariance[0](2, 7) = inf");
  expect_rejected([](FnnModel& m) { m.learner.cost_filtered = kNan; },
                  "model learner.cost_filtered = nan: must be finite and >= 0");
  expect_rejected([](FnnModel& m) { m.learner.cost_filtered = kInf; }, "model learner.cost_filtered = inf");
  expect_rejected([](FnnModel& m) { m.learner.cost_filtered = -1.0; }, "model learner.cost_filtered = -1");
}

TEST(FnnModelValidate, Fnn5WeightsAreChecked) {
  FnnFeedControllerConfig c;
  c.membership = MembershipKind::kFnn5;
  FnnModel m = c.default_model();
  ASSERT_NO_THROW(m.validate());
  m.params.w23(13, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(
      {
        try {
          m.validate();
        } catch (const std::invalid_argument& e) {
          EXPECT_THAT(e.what(), HasSubstr("model params.w23(13, 2) = nan"));
          throw;
        }
      },
      std::invalid_argument);
}

// The controller does not take a learner state it could never leave EBP from.
TEST(FnnModelValidate, TheControllerRejectsANanFilteredCost) {
  FnnModel m = model_with_covariance();
  m.learner.cost_filtered = std::numeric_limits<double>::quiet_NaN();
  FnnFeedController ctl(FnnFeedControllerConfig{});
  EXPECT_THROW(ctl.load_model(m), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::core
