#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/charge_amplifier.hpp"
#include "sim/dynamometer.hpp"
#include "sim/pcl818hg.hpp"
#include "sim/second_order_filter.hpp"

namespace cncfnn::sim {
namespace {

TEST(SecondOrderFilter, UnityDcGain) {
  SecondOrderFilter f(2000.0, 0.05, 1.0 / 20000.0);
  double y = 0.0;
  for (int i = 0; i < 20000; ++i) y = f.step(3.0);
  EXPECT_NEAR(y, 3.0, 1e-9);
}

// Steady-state amplitude of a sine through the filter.
double gain_at(double f_hz, double fn_hz, double zeta, double fs_hz) {
  SecondOrderFilter f(fn_hz, zeta, 1.0 / fs_hz);
  double peak = 0.0;
  const int n = static_cast<int>(fs_hz);  // 1 s
  for (int i = 0; i < n; ++i) {
    const double y = f.step(std::sin(2 * std::numbers::pi * f_hz * i / fs_hz));
    if (i > n / 2) peak = std::max(peak, std::abs(y));
  }
  return peak;
}

TEST(SecondOrderFilter, LightlyDampedResonancePeaksNearOneOverTwoZeta) {
  // |G(j wn)| = 1 / (2 zeta) = 10 for zeta 0.05; sampled at 200 kHz to keep ZOH error small.
  EXPECT_NEAR(gain_at(2000.0, 2000.0, 0.05, 200000.0), 10.0, 0.3);
  EXPECT_NEAR(gain_at(40.0, 2000.0, 0.05, 200000.0), 1.0, 0.01);
}

TEST(SecondOrderFilter, ButterworthIsThreeDecibelsDownAtCutoff) {
  EXPECT_NEAR(gain_at(1000.0, 1000.0, std::numbers::sqrt2 / 2, 200000.0), std::numbers::sqrt2 / 2, 0.01);
}

TEST(Dynamometer, ChargeIsSensitivityTimesForceAndFlagsOverRange) {
  Dynamometer d(DynamometerParams{}, 1.0 / 20000.0);
  DynamometerCharge q;
  for (int i = 0; i < 4000; ++i) q = d.step({100.0, -200.0, 300.0});
  EXPECT_NEAR(q.qx_pc, -750.0, 1e-6);
  EXPECT_NEAR(q.qy_pc, 1500.0, 1e-6);
  EXPECT_NEAR(q.qz_pc, -1110.0, 1e-6);
  EXPECT_FALSE(q.over_range);
  for (int i = 0; i < 4000; ++i) q = d.step({6000.0, 0.0, 0.0});
  EXPECT_TRUE(q.over_range);
}

TEST(ChargeAmplifier, ScalesChargeToVoltsAndClipsAtTheRails) {
  ChargeAmplifierParams p;
  p.noise_n_rms = 0.0;
  p.drift_pc_per_s = 0.0;
  ChargeAmplifier amp(p, 7.5, 7.5, 3.7, 1.0 / 20000.0);
  Rng rng(1);
  AmplifierOutput v;
  // 500 N in x: -3750 pC -> 500 / 200 = 2.5 V.
  for (int i = 0; i < 2000; ++i) v = amp.step({-3750.0, 0.0, 0.0, false}, rng);
  EXPECT_NEAR(v.vx_v, 2.5, 1e-6);
  for (int i = 0; i < 2000; ++i) v = amp.step({-7.5 * 3000.0, 0.0, 0.0, false}, rng);
  EXPECT_DOUBLE_EQ(v.vx_v, 10.0);
}

TEST(ChargeAmplifier, NoiseHasTheConfiguredRms) {
  ChargeAmplifierParams p;
  p.noise_n_rms = 2.0;
  p.drift_pc_per_s = 0.0;
  ChargeAmplifier amp(p, 7.5, 7.5, 3.7, 1.0 / 20000.0);
  Rng rng(7);
  double sum2 = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double fx = amp.step({}, rng).vx_v * p.scale_xy_n_per_v;
    sum2 += fx * fx;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 2.0, 0.05);
}

TEST(ChargeAmplifier, DriftRampsTheOutputAtChargeRateOverSensitivityAndScale) {
  ChargeAmplifierParams p;
  p.noise_n_rms = 0.0;
  p.drift_pc_per_s = 0.03;
  ChargeAmplifier amp(p, 7.5, 7.5, 3.7, 1.0 / 1000.0);
  Rng rng(1);
  AmplifierOutput v;
  for (int i = 0; i < 100000; ++i) v = amp.step({}, rng);  // 100 s
  // 3 pC of drift -> -3 / (7.5 * 200) V, i.e. -0.4 N in x.
  EXPECT_NEAR(v.vx_v * p.scale_xy_n_per_v, -0.4, 0.001);
  EXPECT_NEAR(v.vz_v * p.scale_z_n_per_v, -3.0 / 3.7, 0.001);
}

TEST(Pcl818hg, LsbIsSpanOver4096AndZeroVoltsIsMidScale) {
  const AdRange r = kPcl818hgRanges[8];
  EXPECT_DOUBLE_EQ(r.min_v, -10.0);
  EXPECT_DOUBLE_EQ(r.max_v, 10.0);
  EXPECT_DOUBLE_EQ(r.lsb_v(), 20.0 / 4096.0);
  EXPECT_EQ(ad_code(0.0, r), 2048);
  EXPECT_EQ(ad_code(r.lsb_v() * 0.99, r), 2048);
  EXPECT_EQ(ad_code(r.lsb_v() * 1.01, r), 2049);
  EXPECT_EQ(ad_code(-r.lsb_v() * 0.01, r), 2047);
  EXPECT_DOUBLE_EQ(kPcl818hgRanges[3].lsb_v(), 0.01 / 4096.0);
}

TEST(Pcl818hg, SaturatesAtTheRails) {
  const AdRange r = kPcl818hgRanges[0];  // +-5 V
  EXPECT_EQ(ad_code(7.0, r), kAdMaxCode);
  EXPECT_EQ(ad_code(5.0, r), kAdMaxCode);
  EXPECT_EQ(ad_code(-5.0, r), 0);
  EXPECT_EQ(ad_code(-9.0, r), 0);
  EXPECT_TRUE(ad_at_rail(ad_code(7.0, r)));
  EXPECT_FALSE(ad_at_rail(ad_code(4.9, r)));
  EXPECT_EQ(ad_code(std::nan(""), r), 0);
}

TEST(Pcl818hg, WordCarriesCodeInTheHighTwelveBitsAndChannelInTheLowNibble) {
  EXPECT_EQ(ad_word(2, 0xABC), 0xABC2);
  const AdSample s = decode_ad_word(0xABC2);
  EXPECT_EQ(s.channel, 2);
  EXPECT_EQ(s.code, 0xABC);
  for (std::uint8_t ch = 0; ch < 16; ++ch) {
    for (std::uint16_t code : {0, 1, 2048, 4095}) {
      const AdSample back = decode_ad_word(ad_word(ch, code));
      EXPECT_EQ(back.channel, ch);
      EXPECT_EQ(back.code, code);
    }
  }
}

TEST(Pcl818hg, DecodedVoltageIsWithinHalfAnLsb) {
  const AdRange r = kPcl818hgRanges[9];  // +-1 V
  for (double v = -0.99; v < 0.99; v += 0.0173) {
    EXPECT_NEAR(ad_volts(ad_code(v, r), r), v, 0.5 * r.lsb_v() + 1e-12) << v;
  }
}

}  // namespace
}  // namespace cncfnn::sim
