#include "sim/machine_model.hpp"

#include "sim/ad_decoder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <new>
#include <numbers>
#include <vector>

// Allocation counter for the no-allocation-per-step proof.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cncfnn::sim {
namespace {

MachineConfig steady_slot(double x_start_mm = 0.0) {
  MachineConfig c;
  c.material = {"Ti6Al4V", 2000, 750, 600, 30, 45, 2, "test"};
  c.geometry = CutGeometry({{-50.0, 200.0, 3.0, 3.0, 20.0}});
  c.cnc.path_start_mm = x_start_mm;
  c.cnc.path_end_mm = 190.0;
  return c;
}

// Decoded newtons of one channel from the words of an advance.
void decode(const MachineModel& m, std::uint8_t channel, double n_per_v, std::vector<double>& out) {
  for (std::uint16_t w : m.ad_words()) {
    const AdSample s = decode_ad_word(w);
    if (s.channel == channel) out.push_back(ad_volts(s.code, m.ad_range()) * n_per_v);
  }
}

TEST(MachineModel, SameSeedGivesIdenticalWordsAndDifferentSeedDoesNot) {
  MachineModel a(steady_slot(), 42);
  MachineModel b(steady_slot(), 42);
  MachineModel c(steady_slot(), 43);
  bool differs = false;
  for (int i = 0; i < 500; ++i) {
    a.advance(1'000'000);
    b.advance(1'000'000);
    c.advance(1'000'000);
    ASSERT_EQ(a.ad_words().size(), b.ad_words().size());
    for (std::size_t k = 0; k < a.ad_words().size(); ++k) ASSERT_EQ(a.ad_words()[k], b.ad_words()[k]) << i;
    for (std::size_t k = 0; k < a.ad_words().size(); ++k) differs = differs || a.ad_words()[k] != c.ad_words()[k];
  }
  EXPECT_TRUE(differs);
}

TEST(MachineModel, WordsComeInChannelOrderAtTheScanRate) {
  MachineModel m(steady_slot(), 1);
  m.advance(1'000'000);  // 1 ms at 20 kHz: 20 scans
  ASSERT_EQ(m.ad_words().size(), 60u);
  for (std::size_t k = 0; k < 60; ++k) EXPECT_EQ(decode_ad_word(m.ad_words()[k]).channel, k % 3);
  // Split advances keep the total: 0.3 + 0.7 ms.
  m.advance(300'000);
  const std::size_t first = m.ad_words().size();
  m.advance(700'000);
  EXPECT_EQ(first + m.ad_words().size(), 60u);
}

TEST(MachineModel, AirCutReadsOnlyNoise) {
  MachineConfig c = steady_slot();
  c.geometry = CutGeometry({{150.0, 160.0, 3.0, 3.0, 20.0}});
  MachineModel m(c, 3);
  std::vector<double> fy;
  for (int i = 0; i < 300; ++i) {
    m.advance(1'000'000);
    decode(m, 1, m.scale_y_n_per_v(), fy);
    ASSERT_EQ(m.truth().force.fy_n, 0.0);
  }
  double sum2 = 0.0;
  for (double v : fy) sum2 += v * v;
  EXPECT_LT(std::sqrt(sum2 / fy.size()), 3.0);  // 2 N rms noise + 1 N LSB
}

TEST(MachineModel, ToothPassingFrequencyDominatesTheSpectrum) {
  MachineModel m(steady_slot(), 5);
  std::vector<double> fy;
  for (int i = 0; i < 500; ++i) m.advance(1'000'000);  // feed settled
  for (int i = 0; i < 1000; ++i) {
    m.advance(1'000'000);
    decode(m, 1, m.scale_y_n_per_v(), fy);
  }
  const double fs = 20000.0;
  double mean = 0.0;
  for (double v : fy) mean += v / fy.size();
  const auto amplitude = [&](double f_hz) {
    std::complex<double> acc = 0.0;
    for (std::size_t k = 0; k < fy.size(); ++k) {
      acc += (fy[k] - mean) * std::polar(1.0, -2 * std::numbers::pi * f_hz * k / fs);
    }
    return 2.0 * std::abs(acc) / fy.size();
  };
  const double tooth = 2 * 1200.0 / 60.0;  // 40 Hz
  const double at_tooth = amplitude(tooth);
  EXPECT_GT(at_tooth, 50.0);
  for (const double off : {13.0, 27.0, 33.0, 47.0, 55.0}) EXPECT_GT(at_tooth, 20.0 * amplitude(off)) << off;
  EXPECT_LT(amplitude(20.0), 0.05 * at_tooth);  // spindle frequency: teeth identical, no runout
}

TEST(MachineModel, MeasuredMeanForceTracksTheModelThroughTheInstrumentChain) {
  MachineModel m(steady_slot(), 9);
  for (int i = 0; i < 500; ++i) m.advance(1'000'000);
  double measured = 0.0, truth = 0.0;
  int n = 0;
  std::vector<double> fy;
  for (int i = 0; i < 500; ++i) {  // 20 tooth periods
    m.advance(1'000'000);
    fy.clear();
    decode(m, 1, m.scale_y_n_per_v(), fy);
    for (double v : fy) {
      measured += v;
      ++n;
    }
    truth += m.truth().force.fy_n;
  }
  measured /= n;
  EXPECT_GT(measured, 100.0);
  // Truth sampled once per ms is a coarse mean; compare within 5 %.
  EXPECT_NEAR(measured, truth / 500, 0.05 * measured);
}

TEST(MachineModel, AdvanceAllocatesNothing) {
  MachineModel m(steady_slot(), 11);
  m.advance(1'000'000);
  const long before = g_allocations.load();
  for (int i = 0; i < 2000; ++i) {
    m.cnc().write_g012(FanucCnc::g012_from_percent(80 + i % 40));
    m.advance(1'000'000);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(MachineModel, ForceBeyondTheAmplifierScaleSaturatesTheAdAtItsRail) {
  MachineConfig c = steady_slot();
  c.amplifier.scale_xy_n_per_v = 20.0;  // +-10 V = +-200 N: the cut clips
  MachineModel m(c, 13);
  AdDecoderConfig d;
  d.scale_x_n_per_v = d.scale_y_n_per_v = 20.0;
  std::array<DecodedForce, 64> out{};
  std::uint32_t flags = 0;
  double peak = 0.0;
  for (int i = 0; i < 600; ++i) {
    m.advance(1'000'000);
    const std::size_t n = decode_ad_block(m.ad_words(), d, out, flags);
    for (std::size_t k = 0; k < n; ++k) peak = std::max(peak, std::abs(out[k].fy_n));
  }
  EXPECT_NE(flags & kAdDecodeFlagRail, 0u);
  EXPECT_LE(peak, 200.0);
  EXPECT_GT(peak, 199.0);
}

TEST(MachineModel, DecoderFlagsAWordFromAnotherChannel) {
  MachineModel m(steady_slot(), 1);
  m.advance(1'000'000);
  AdDecoderConfig d;
  d.channel_y = 5;  // the driver expects y on channel 5; the card sends channel 1
  std::array<DecodedForce, 64> out{};
  std::uint32_t flags = 0;
  EXPECT_EQ(decode_ad_block(m.ad_words(), d, out, flags), 0u);
  EXPECT_EQ(flags, static_cast<std::uint32_t>(kAdDecodeFlagWrongChannel));
}

TEST(MachineModel, RejectsTooFastAScanRate) {
  MachineConfig c = steady_slot();
  c.adc.scan_rate_hz = 40000.0;  // 120 kS/s over three channels
  EXPECT_THROW(MachineModel(c, 1), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::sim

namespace cncfnn::sim {
namespace {

TEST(MachineModelFaults, DropWordsGivesAnEmptyBlockWhileTheMachineRuns) {
  MachineModel m(steady_slot(), 1);
  m.set_fault_injection({.drop_words = true});
  const double x0 = m.cnc().position_mm();
  for (int i = 0; i < 300; ++i) {
    m.advance(1'000'000);
    ASSERT_TRUE(m.ad_words().empty());
  }
  EXPECT_GT(m.cnc().position_mm(), x0);
  m.set_fault_injection({});
  m.advance(1'000'000);
  EXPECT_EQ(m.ad_words().size(), 60u);  // 20 scans per ms at the default 20 kHz
}

TEST(MachineModelFaults, FreezeRepeatsTheLastScan) {
  MachineModel m(steady_slot(), 1);
  for (int i = 0; i < 300; ++i) m.advance(1'000'000);
  m.set_fault_injection({.freeze_words = true});
  m.advance(1'000'000);
  const auto w = m.ad_words();
  for (std::size_t k = 3; k < w.size(); ++k) EXPECT_EQ(w[k], w[k % 3]);
}

TEST(MachineModelFaults, RailAndWrongChannelAreWhatTheDecoderFlags) {
  MachineModel m(steady_slot(), 1);
  m.set_fault_injection({.rail_channel = 1});
  m.advance(1'000'000);
  AdDecoderConfig d;
  std::array<DecodedForce, 64> out{};
  std::uint32_t flags = 0;
  EXPECT_EQ(decode_ad_block(m.ad_words(), d, out, flags), 20u);
  EXPECT_EQ(flags, static_cast<std::uint32_t>(kAdDecodeFlagRail));
  EXPECT_EQ(decode_ad_word(m.ad_words()[1]).code, kAdMaxCode);
  m.set_fault_injection({.wrong_channel = true});
  m.advance(1'000'000);
  flags = 0;
  EXPECT_EQ(decode_ad_block(m.ad_words(), d, out, flags), 0u);
  EXPECT_EQ(flags, static_cast<std::uint32_t>(kAdDecodeFlagWrongChannel));
}

TEST(MachineModelFaults, ForceScaleOverloadsOrBreaksTheTool) {
  MachineModel a(steady_slot(), 1), b(steady_slot(), 1);
  b.set_fault_injection({.force_scale = 2.0});
  double fa = 0.0, fb = 0.0;
  for (int i = 0; i < 400; ++i) {
    a.advance(1'000'000);
    b.advance(1'000'000);
    fa = std::max(fa, a.truth().force.fy_n);
    fb = std::max(fb, b.truth().force.fy_n);
  }
  EXPECT_NEAR(fb, 2.0 * fa, 1e-9 * fa);
  b.set_fault_injection({.force_scale = 0.0});
  b.advance(1'000'000);
  EXPECT_EQ(b.truth().force.fy_n, 0.0);
}

}  // namespace
}  // namespace cncfnn::sim
