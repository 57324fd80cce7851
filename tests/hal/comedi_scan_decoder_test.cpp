// The comedi force source's decoding without a device: raw codes -> volts ->
// N against hand-computed values, stamps from the scan period, and read
// results (EPIPE, ENODEV, EAGAIN, end of stream, silence) -> SensorFault bits.

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "hal/comedi_scan_decoder.hpp"
#include "tests/daemon/alloc_lock_counter.hpp"

namespace cncfnn::hal {
namespace {

constexpr std::int64_t kMs = 1'000'000;

// x on scan position 0, y not wired, z on position 1: +-10 V over 16 bits.
ComediScanLayout two_channel_layout() {
  ComediScanLayout l;
  l.channels = 2;
  l.bytes_per_sample = 2;
  l.maxdata = 65535;
  l.axes[0] = {0, linear_range_polynomial(-10.0, 10.0, 65535), 500.0};
  l.axes[1] = {-1, {}, 0.0};
  l.axes[2] = {1, linear_range_polynomial(-10.0, 10.0, 65535), -200.0};
  l.scan_period_ns = 1 * kMs;
  l.stale_timeout_ns = 5 * kMs;
  return l;
}

std::vector<std::uint8_t> scans16(std::initializer_list<std::uint16_t> codes) {
  std::vector<std::uint8_t> b(codes.size() * 2);
  std::size_t i = 0;
  for (std::uint16_t c : codes) std::memcpy(b.data() + 2 * i++, &c, 2);
  return b;
}

TEST(ComediConversion, LinearRangeMatchesHandComputedVolts) {
  const ComediPolynomial p = linear_range_polynomial(-10.0, 10.0, 65535);
  EXPECT_DOUBLE_EQ(to_volts(p, 0), -10.0);
  EXPECT_DOUBLE_EQ(to_volts(p, 65535), 10.0);
  // -10 + 20 * 32768 / 65535 = 10 / 65535 = 1.5259021896696422e-4 V
  EXPECT_NEAR(to_volts(p, 32768), 1.5259021896696422e-4, 1e-15);
  // PCL-818HG's +-0.005 V range over 12 bits: code 3000 -> -0.005 + 0.01 * 3000 / 4095
  const ComediPolynomial hg = linear_range_polynomial(-0.005, 0.005, 4095);
  EXPECT_NEAR(to_volts(hg, 3000), 0.0023260073260073263, 1e-15);
}

TEST(ComediConversion, CalibrationPolynomialUsesItsExpansionOrigin) {
  ComediPolynomial p;
  p.order = 2;
  p.origin = 100.0;
  p.c = {1.0, 0.5, 0.25, 99.0};  // c[3] beyond the order: unused
  EXPECT_DOUBLE_EQ(to_volts(p, 104), 1.0 + 0.5 * 4 + 0.25 * 16);  // 7 V
  EXPECT_DOUBLE_EQ(to_volts(p, 100), 1.0);
  EXPECT_DOUBLE_EQ(to_volts(p, 96), 1.0 - 2.0 + 4.0);
}

TEST(ComediScanDecoder, ScansBecomeNewtonsPerAxis) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  // x: code 49151 -> -10 + 20 * 49151 / 65535 = 4.99992370489 V -> *500 N/V
  // z: code 16384 -> -10 + 20 * 16384 / 65535 = -4.99992370489 V -> *-200 N/V
  const auto b = scans16({49151, 16384});
  d.add_bytes(b, out);
  EXPECT_EQ(d.end_block(1 * kMs, out), Status::kOk);
  ASSERT_EQ(out.count, 1u);
  EXPECT_NEAR(out.samples[0].fx_n, 500.0 * (-10.0 + 20.0 * 49151.0 / 65535.0), 1e-9);
  EXPECT_NEAR(out.samples[0].fx_n, 2499.9618524452582, 1e-9);
  EXPECT_DOUBLE_EQ(out.samples[0].fy_n, 0.0);  // not wired
  EXPECT_NEAR(out.samples[0].fz_n, 999.9847409781034, 1e-9);
  EXPECT_EQ(out.fault_flags, 0u);
  EXPECT_EQ(d.stats().scans, 1u);
}

TEST(ComediScanDecoder, ThirtyTwoBitSamplesAreRead) {
  ComediScanLayout l;
  l.channels = 1;
  l.bytes_per_sample = 4;
  l.maxdata = 0xFFFFFF;  // 24-bit converter in lsampl_t
  l.axes[0] = {0, linear_range_polynomial(-10.0, 10.0, 0xFFFFFF), 100.0};
  ComediScanDecoder d(l);
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  const std::uint32_t code = 0xC00000;  // 3/4 of full scale: +5 V (to 24 bits)
  std::uint8_t b[4];
  std::memcpy(b, &code, 4);
  d.add_bytes(b, out);
  ASSERT_EQ(d.end_block(kMs, out), Status::kOk);
  EXPECT_NEAR(out.samples[0].fx_n, 100.0 * (-10.0 + 20.0 * 0xC00000 / double(0xFFFFFF)), 1e-9);
  EXPECT_NEAR(out.samples[0].fx_n, 500.0, 1e-3);
}

TEST(ComediScanDecoder, AScanSplitAcrossReadsIsCompletedByTheNext) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  const auto b = scans16({40000, 30000, 41000, 31000});
  d.add_bytes(std::span(b).first(5), out);  // one scan (4 bytes) and half a sample
  EXPECT_EQ(out.count, 1u);
  d.add_bytes(std::span(b).subspan(5), out);
  EXPECT_EQ(d.end_block(kMs, out), Status::kOk);
  ASSERT_EQ(out.count, 2u);
  EXPECT_NEAR(out.samples[1].fx_n, 500.0 * (-10.0 + 20.0 * 41000.0 / 65535.0), 1e-9);
  EXPECT_NEAR(out.samples[1].fz_n, -200.0 * (-10.0 + 20.0 * 31000.0 / 65535.0), 1e-9);
}

TEST(ComediScanDecoder, StampsAreOneScanPeriodApartEndingNowAndNeverGoBack) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  const auto b = scans16({1000, 1000, 2000, 2000, 3000, 3000});
  d.add_bytes(b, out);
  ASSERT_EQ(d.end_block(10 * kMs, out), Status::kOk);
  ASSERT_EQ(out.count, 3u);
  EXPECT_EQ(out.samples[0].t_ns, 8 * kMs);
  EXPECT_EQ(out.samples[1].t_ns, 9 * kMs);
  EXPECT_EQ(out.samples[2].t_ns, 10 * kMs);
  EXPECT_EQ(out.t_ns, 10 * kMs);
  // The next period brings three scans after only 1 ms: the stamps clamp at the last one.
  d.begin_block(out);
  d.add_bytes(b, out);
  ASSERT_EQ(d.end_block(11 * kMs, out), Status::kOk);
  EXPECT_EQ(out.samples[0].t_ns, 10 * kMs);
  EXPECT_EQ(out.samples[1].t_ns, 10 * kMs);
  EXPECT_EQ(out.samples[2].t_ns, 11 * kMs);
}

TEST(ComediScanDecoder, ALatePeriodKeepsTheNewestScans) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  std::vector<std::uint8_t> b;
  for (std::uint16_t i = 0; i < 100; ++i) {
    const auto s = scans16({static_cast<std::uint16_t>(1000 + i), 32768});
    b.insert(b.end(), s.begin(), s.end());
  }
  d.add_bytes(b, out);
  EXPECT_EQ(d.end_block(100 * kMs, out), Status::kOk);
  ASSERT_EQ(out.count, kMaxForceSamplesPerBlock);
  EXPECT_NEAR(out.samples[out.count - 1].fx_n, 500.0 * (-10.0 + 20.0 * 1099.0 / 65535.0), 1e-9);
  EXPECT_NEAR(out.samples[0].fx_n, 500.0 * (-10.0 + 20.0 * (1100.0 - 64.0) / 65535.0), 1e-9);
  EXPECT_EQ(d.stats().dropped_scans, 100u - kMaxForceSamplesPerBlock);
  EXPECT_EQ(d.stats().scans, 100u);
}

TEST(ComediScanDecoder, CodesAtTheRailsAreFlaggedButKept) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  const auto b = scans16({65535, 0});
  d.add_bytes(b, out);
  EXPECT_EQ(d.end_block(kMs, out), Status::kFault);
  EXPECT_EQ(out.fault_flags, static_cast<std::uint32_t>(kSensorFaultRail));
  ASSERT_EQ(out.count, 1u);
  EXPECT_DOUBLE_EQ(out.samples[0].fx_n, 5000.0);
  EXPECT_EQ(d.stats().rail_samples, 2u);
}

TEST(ComediScanDecoder, ReadResultsAreClassifiedFromReturnAndErrno) {
  EXPECT_EQ(classify_read(12, 0), ComediReadResult::kData);
  EXPECT_EQ(classify_read(-1, EAGAIN), ComediReadResult::kWouldBlock);
  EXPECT_EQ(classify_read(-1, EINTR), ComediReadResult::kWouldBlock);
  EXPECT_EQ(classify_read(0, 0), ComediReadResult::kEndOfStream);
  EXPECT_EQ(classify_read(-1, EPIPE), ComediReadResult::kOverrun);
  EXPECT_EQ(classify_read(-1, ENODEV), ComediReadResult::kDeviceGone);
  EXPECT_EQ(classify_read(-1, EIO), ComediReadResult::kDeviceGone);
  EXPECT_EQ(classify_read(-1, EBADF), ComediReadResult::kDeviceGone);
}

TEST(ComediScanDecoder, NoScansBecomeStaleOnlyAfterTheTimeout) {
  ComediScanDecoder d(two_channel_layout());  // 5 ms timeout
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  d.add_result(ComediReadResult::kWouldBlock);
  EXPECT_EQ(d.end_block(5 * kMs, out), Status::kStale);
  EXPECT_EQ(out.fault_flags, 0u);  // not yet
  d.begin_block(out);
  d.add_result(ComediReadResult::kWouldBlock);
  EXPECT_EQ(d.end_block(5 * kMs + 1, out), Status::kStale);
  EXPECT_EQ(out.fault_flags, static_cast<std::uint32_t>(kSensorFaultStale));
  EXPECT_EQ(d.stats().stale_events, 1u);
  EXPECT_FALSE(d.stream_ended());  // silence alone does not end the stream
  // Scans again: fresh.
  d.begin_block(out);
  const auto b = scans16({40000, 30000});
  d.add_bytes(b, out);
  EXPECT_EQ(d.end_block(7 * kMs, out), Status::kOk);
  EXPECT_EQ(out.fault_flags, 0u);
}

TEST(ComediScanDecoder, OverrunLatchesTheCounterFaultThenGoesStale) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  const auto b = scans16({40000, 30000});
  d.add_bytes(b, out);  // the scans before the overflow still count
  d.add_result(classify_read(-1, EPIPE));
  EXPECT_EQ(d.end_block(kMs, out), Status::kFault);
  EXPECT_EQ(out.fault_flags, static_cast<std::uint32_t>(kSensorFaultCounter));
  EXPECT_EQ(out.count, 1u);
  EXPECT_TRUE(d.stream_ended());
  d.begin_block(out);
  d.add_result(classify_read(0, 0));  // after EPIPE the kernel reports the end of the command
  EXPECT_EQ(d.end_block(7 * kMs, out), Status::kStale);
  EXPECT_EQ(out.fault_flags, kSensorFaultCounter | kSensorFaultStale | kSensorFaultBusOff);
  EXPECT_EQ(d.stats().overruns, 1u);
  // A new activation clears it.
  d.start(8 * kMs);
  d.begin_block(out);
  d.add_bytes(b, out);
  EXPECT_EQ(d.end_block(9 * kMs, out), Status::kOk);
  EXPECT_FALSE(d.stream_ended());
}

TEST(ComediScanDecoder, DeviceGoneLatchesBusOffEveryPeriod) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  d.begin_block(out);
  d.add_result(classify_read(-1, ENODEV));
  EXPECT_EQ(d.end_block(kMs, out), Status::kFault);
  EXPECT_EQ(out.fault_flags, static_cast<std::uint32_t>(kSensorFaultBusOff));
  for (int i = 2; i < 10; ++i) {
    d.begin_block(out);
    EXPECT_NE(d.end_block(i * kMs, out), Status::kOk);
    EXPECT_NE(out.fault_flags & kSensorFaultBusOff, 0u);
  }
  EXPECT_NE(out.fault_flags & kSensorFaultStale, 0u);
  EXPECT_EQ(d.stats().device_errors, 1u);
  const LinkCounters c = to_link_counters(d.stats());
  EXPECT_EQ(c.rx_failures, 1u);
  EXPECT_EQ(c.stream_timeouts, 1u);
}

TEST(ComediScanDecoder, RealTimePathAllocatesNothingAndTakesNoLock) {
  ComediScanDecoder d(two_channel_layout());
  d.start(0);
  ForceBlock out;
  const auto b = scans16({40000, 30000, 41000, 31000, 42000, 65535});
  test::reset_counts();
  test::set_counting_on_this_thread(true);
  std::uint64_t scans = 0;
  for (int i = 1; i <= 100'000; ++i) {
    d.begin_block(out);
    d.add_bytes(std::span(b).first(static_cast<std::size_t>(i % 7)), out);  // splits scans across periods
    if (i % 1000 == 0) d.add_result(ComediReadResult::kWouldBlock);
    (void)d.end_block(static_cast<std::int64_t>(i) * kMs, out);
    scans += out.count;
  }
  test::set_counting_on_this_thread(false);
  EXPECT_EQ(test::counted_allocations(), 0u);
  EXPECT_EQ(test::counted_locks(), 0u);
  EXPECT_EQ(scans, d.stats().scans);
  EXPECT_EQ(scans, 75'000u);  // sum of i % 7 over 1..100000 = 300000 bytes, 4 per scan
  // The counter does count: one allocation on this thread shows.
  test::set_counting_on_this_thread(true);
  void* volatile p = ::operator new(16);
  test::set_counting_on_this_thread(false);
  ::operator delete(p);
  EXPECT_GE(test::counted_allocations(), 1u);
}

}  // namespace
}  // namespace cncfnn::hal
