#include "daemon/spsc_channel.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "daemon/telemetry_record.hpp"

namespace cncfnn::daemon {
namespace {

TEST(SpscChannel, DropsAndCountsWhenFullInsteadOfWaiting) {
  SpscChannel<TelemetryRecord> ch(100);
  TelemetryRecord r;
  int accepted = 0;
  for (int i = 0; i < 150; ++i) {
    r.cycle = static_cast<std::uint64_t>(i);
    accepted += ch.try_push(r) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 100);
  EXPECT_EQ(ch.dropped(), 50u);
  TelemetryRecord out;
  ASSERT_TRUE(ch.try_pop(out));
  EXPECT_EQ(out.cycle, 0u);
}

TEST(SpscChannel, DeliversInOrderAcrossThreads) {
  SpscChannel<TelemetryRecord> ch(1024);
  constexpr std::uint64_t kN = 200'000;
  std::thread producer([&] {
    TelemetryRecord r;
    for (std::uint64_t i = 0; i < kN; ++i) {
      r.cycle = i;
      while (!ch.try_push(r)) {
      }
    }
  });
  std::uint64_t expect = 0;
  TelemetryRecord out;
  while (expect < kN) {
    if (ch.try_pop(out)) {
      ASSERT_EQ(out.cycle, expect);
      ++expect;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace cncfnn::daemon
