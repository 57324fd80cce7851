#include "core/fopdt_identification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace cncfnn::core {
namespace {

struct Trace {
  std::vector<double> t;
  std::vector<double> y;
};

Trace fopdt_trace(const FopdtModel& m, double du, double y0, double noise, unsigned seed) {
  Trace tr;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise > 0.0 ? noise : 1.0);
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.01 * i;
    tr.t.push_back(t);
    tr.y.push_back(fopdt_step_response(m, t, du, y0) + (noise > 0.0 ? n(rng) : 0.0));
  }
  return tr;
}

}  // namespace

TEST(FopdtIdentification, RecoversAnExactFirstOrderPlusDeadTimeResponse) {
  const FopdtModel truth{2.5, 0.6, 0.35};
  const Trace tr = fopdt_trace(truth, -0.4, 10.0, 0.0, 0);
  const FopdtFit fit = identify_fopdt(tr.t, tr.y, -0.4, 10.0);
  EXPECT_NEAR(fit.model.gain, 2.5, 1e-6);
  EXPECT_NEAR(fit.model.time_constant_s, 0.6, 1e-6);
  EXPECT_NEAR(fit.model.dead_time_s, 0.35, 1e-6);
  EXPECT_LT(fit.rms_error, 1e-8);
}

TEST(FopdtIdentification, StaysCloseUnderMeasurementNoise) {
  const FopdtModel truth{1.2, 0.9, 0.2};
  const Trace tr = fopdt_trace(truth, 1.0, 0.0, 0.01, 42);
  const FopdtFit fit = identify_fopdt(tr.t, tr.y, 1.0, 0.0);
  EXPECT_NEAR(fit.model.gain, 1.2, 0.02);
  EXPECT_NEAR(fit.model.time_constant_s, 0.9, 0.05);
  EXPECT_NEAR(fit.model.dead_time_s, 0.2, 0.03);
  EXPECT_NEAR(fit.rms_error, 0.01, 0.002);  // the residual is the noise
}

// A second-order lag 1 / (1 + 0.5 s)^2 is not FOPDT: the fit must still give
// the gain within a few per cent and a dead time standing in for the extra lag.
TEST(FopdtIdentification, ApproximatesAHigherOrderLagWithPositiveDeadTime) {
  Trace tr;
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.01 * i;
    tr.t.push_back(t);
    tr.y.push_back(1.0 - (1.0 + t / 0.5) * std::exp(-t / 0.5));
  }
  const FopdtFit fit = identify_fopdt(tr.t, tr.y, 1.0, 0.0);
  EXPECT_NEAR(fit.model.gain, 1.0, 0.03);
  EXPECT_GT(fit.model.dead_time_s, 0.05);
  EXPECT_LT(fit.model.dead_time_s, 0.5);
  EXPECT_GT(fit.model.time_constant_s, 0.5);
  EXPECT_LT(fit.model.time_constant_s, 1.0);
  EXPECT_LT(fit.rms_error, 0.02);
}

TEST(FopdtIdentification, RejectsBadInputWithAClearMessage) {
  const Trace tr = fopdt_trace({1.0, 0.5, 0.1}, 1.0, 0.0, 0.0, 0);
  EXPECT_THROW((void)identify_fopdt(tr.t, std::vector<double>(3, 0.0), 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)identify_fopdt(tr.t, tr.y, 0.0, 0.0), std::invalid_argument);
  std::vector<double> flat(tr.t.size(), 5.0);
  EXPECT_THROW((void)identify_fopdt(tr.t, flat, 1.0, 5.0), std::invalid_argument);
  std::vector<double> times = tr.t;
  times[7] = times[6];
  try {
    (void)identify_fopdt(times, tr.y, 1.0, 0.0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 7"), std::string::npos) << e.what();
  }
  std::vector<double> nan_y = tr.y;
  nan_y[3] = std::nan("");
  EXPECT_THROW((void)identify_fopdt(tr.t, nan_y, 1.0, 0.0), std::invalid_argument);
}

}  // namespace cncfnn::core
