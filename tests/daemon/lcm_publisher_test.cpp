// The trace batch fits one UDP datagram at the largest batch the config allows.
#include <gtest/gtest.h>

#include "daemon/daemon_config.hpp"
#include "daemon/lcm_publisher.hpp"

namespace cncfnn::daemon {
namespace {

TEST(LcmPublisher, AFullTraceBatchStaysUnderOneDatagram) {
  cncfnn_lcm::trace_t t{};
  TelemetryRecord r;
  for (std::uint32_t k = 0; k < kMaxTraceBatch; ++k) t.records.push_back(to_lcm(r, 0));
  t.n = static_cast<int16_t>(t.records.size());
  EXPECT_LT(t.getEncodedSize(), 1400);  // LCM fragments messages over about 1400 bytes
}

TEST(LcmPublisher, RejectsAZeroDecimationOrBatch) {
  EXPECT_THROW(LcmPublisher("memq://", LcmChannels{}, TelemetryRates{0, 10}), std::invalid_argument);
  EXPECT_THROW(LcmPublisher("memq://", LcmChannels{}, TelemetryRates{1, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace cncfnn::daemon
