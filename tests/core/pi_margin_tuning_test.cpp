// PI gains from gain and phase margins on an identified FOPDT model: the
// identification recovers a known plant, the margins achieved on the design
// model are the specification, and the tuned PiFeedController really has that
// gain margin on the plant it was tuned for (stable below Am x K, unstable above).
#include "core/pi_margin_tuning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <numbers>
#include <vector>

namespace cncfnn::core {
namespace {

// K e^{-Ls} / (1 + Ts), integrated exactly per 0.5 ms substep with the input
// delayed by a FIFO; sampled every controller period like the simulator.
class FopdtPlant {
 public:
  FopdtPlant(double k, double t, double l, double y0) : k_(k), a_(std::exp(-kSub / t)), y_(y0), y0_(y0) {
    delay_.assign(static_cast<std::size_t>(std::lround(l / kSub)), 0.0);
  }
  // Input as a deviation from the operating point; returns the output after dt.
  double advance(double du, double dt) {
    for (int i = 0; i < static_cast<int>(std::lround(dt / kSub)); ++i) {
      delay_.push_back(du);
      const double u = delay_.front();
      delay_.pop_front();
      y_ = y0_ + k_ * u + a_ * (y_ - y0_ - k_ * u);
    }
    return y_;
  }
  static constexpr double kSub = 0.0005;

 private:
  double k_, a_, y_, y0_;
  std::deque<double> delay_;
};

constexpr double kK = 2.5, kT = 0.1, kL = 0.03, kDt = 0.008;

FopdtModel identified() {
  FopdtPlant plant(kK, kT, kL, 400.0);
  std::vector<double> t, y;
  for (int k = 1; k <= 375; ++k) {
    t.push_back(k * kDt);
    y.push_back(plant.advance(20.0, kDt));
  }
  return identify_fopdt(t, y, 20.0, 400.0).model;
}

TEST(PiMarginTuning, StepTestOfAKnownFopdtPlantRecoversItsParameters) {
  const FopdtModel m = identified();
  EXPECT_NEAR(m.gain, kK, 0.01 * kK);
  EXPECT_NEAR(m.time_constant_s, kT, 0.01 * kT);
  EXPECT_NEAR(m.dead_time_s, kL, 0.01 * kL);
}

TEST(PiMarginTuning, MarginsOnTheDesignModelAreTheSpecificationWithinOnePercent) {
  const FopdtModel m = identified();
  for (const PiMarginSpec spec : {PiMarginSpec{3.0, 60.0}, PiMarginSpec{2.0, 45.0}, PiMarginSpec{4.0, 70.0}}) {
    const PiMarginTuning t = tune_pi_from_margins(m, spec, kDt, PiFeedControllerConfig{});
    ASSERT_TRUE(t.margins.valid());
    EXPECT_TRUE(t.margins.stable());
    EXPECT_NEAR(t.margins.gain_margin, spec.gain_margin, 0.01 * spec.gain_margin);
    EXPECT_NEAR(t.margins.phase_margin_rad * 180.0 / std::numbers::pi, spec.phase_margin_deg,
                0.01 * spec.phase_margin_deg);
    EXPECT_DOUBLE_EQ(t.design_plant.dead_time_s, m.dead_time_s + 0.5 * kDt);
    EXPECT_DOUBLE_EQ(t.config.kp_pct_per_n, t.gains.kc);
    EXPECT_DOUBLE_EQ(t.config.ki_pct_per_n_s, t.gains.kc / t.gains.ti_s);
    EXPECT_TRUE(t.config.tuned_from_margins);
    EXPECT_EQ(PiFeedController(t.config).name(), "pi_gpm");
  }
}

// Peak |F - ref| over the last 2 s of a 6 s closed loop, the plant gain scaled.
double late_error_n(const PiFeedControllerConfig& cfg, double gain_scale) {
  PiFeedControllerConfig c = cfg;
  c.min_override_pct = -1e9;  // no clamp: divergence must show
  c.max_override_pct = 1e9;
  PiFeedController pi(c);
  pi.reset(0.0);
  FopdtPlant plant(gain_scale * kK, kT, kL, 0.0);
  double f = 0.0, u = 0.0, worst = 0.0;
  for (int k = 0; k < 750; ++k) {
    FeedControlInput in{f, 100.0, u, kDt, false};
    u = pi.step(in).override_pct;
    f = plant.advance(u, kDt);
    if (k > 500) worst = std::max(worst, std::abs(f - 100.0));
  }
  return worst;
}

TEST(PiMarginTuning, TunedLoopSettlesAndItsGainMarginIsRealOnThePlant) {
  const PiMarginTuning t = tune_pi_from_margins(identified(), PiMarginSpec{}, kDt, PiFeedControllerConfig{});
  EXPECT_LT(late_error_n(t.config, 1.0), 1e-3);        // nominal: settled on the reference
  EXPECT_LT(late_error_n(t.config, 0.8 * 3.0), 50.0);  // 2.4 K: still stable
  EXPECT_GT(late_error_n(t.config, 1.3 * 3.0), 1e3);   // 3.9 K: oscillation grows
}

TEST(PiMarginTuning, BadSpecificationOrModelIsRejectedByName) {
  PiMarginSpec bad{1.0, 95.0};
  const auto p = bad.problems();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "gain_margin = 1: must be in (1, 20]");
  EXPECT_EQ(p[1], "phase_margin_deg = 95: must be in (0, 90)");
  EXPECT_THROW((void)tune_pi_from_margins(identified(), bad, kDt, {}), std::invalid_argument);
  try {
    (void)tune_pi_from_margins(FopdtModel{-1.0, 0.1, 0.0}, PiMarginSpec{}, kDt, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("K = -1"), std::string::npos) << e.what();
  }
}

TEST(PiMarginTuning, UnreachableSpecificationSaysSo) {
  // A large gain margin means a low loop gain, and that means a large phase
  // margin: Am = 20 with phi_m = 10 deg has no PI solution on this plant.
  try {
    (void)tune_pi_from_margins(FopdtModel{kK, kT, kL}, PiMarginSpec{20.0, 10.0}, kDt, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no stable PI controller gives Am = 20, phi_m = 10 deg"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cncfnn::core
