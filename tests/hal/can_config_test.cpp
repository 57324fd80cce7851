// SocketCanConfig validation: every problem named with key, value and range.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "hal/socketcan_config.hpp"

namespace cncfnn::hal {
namespace {

TEST(CanConfig, DefaultsAreValid) { EXPECT_TRUE(validate(SocketCanConfig{}).empty()); }

TEST(CanConfig, EmptyAndLongInterfaceNamesAreRejected) {
  SocketCanConfig c;
  c.interface = "";
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0], "hal.can.interface = '': must be 1..15 characters (a network interface name)");
  c.interface = "a_very_long_name_x";
  EXPECT_EQ(validate(c).size(), 1u);
  c.interface = "can/0";
  EXPECT_EQ(validate(c)[0], "hal.can.interface = 'can/0': must not contain '/', ':' or white space");
}

TEST(CanConfig, IdAbove11BitsIsRejectedWithHexValue) {
  SocketCanConfig c;
  c.force_id = 0x800;
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0], "hal.can.force_id = 0x800: must be a standard 11-bit ID in [0x0, 0x7FF]");
}

TEST(CanConfig, DuplicateIdsAreRejected) {
  SocketCanConfig c;
  c.status_id = c.force_id;
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0], "hal.can.status_id = 0x110: CAN ID used twice: every stream needs its own ID");
}

TEST(CanConfig, HeartbeatIdCollidingWithStreamIsRejected) {
  SocketCanConfig c;
  c.heartbeat_base_id = 0x100;  // heartbeats 0x110 = force_id, 0x120 = override_id
  const auto p = validate(c);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "hal.can.dynamometer_node = 0x110: CAN ID used twice: every stream needs its own ID");
  EXPECT_EQ(p[1], "hal.can.gateway_node = 0x120: CAN ID used twice: every stream needs its own ID");
}

TEST(CanConfig, TimeoutsOutsideRangeAreRejectedWithRange) {
  SocketCanConfig c;
  c.force_timeout_us = 100;
  c.status_timeout_us = 2000000;
  const auto p = validate(c, "hal.socketcan");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "hal.socketcan.force_timeout_us = 100: must be in [500, 1000000] us");
  EXPECT_EQ(p[1], "hal.socketcan.status_timeout_us = 2000000: must be in [1000, 1000000] us");
}

TEST(CanConfig, HeartbeatMonitoringCanBeSwitchedOffWithZero) {
  SocketCanConfig c;
  c.heartbeat_timeout_us = 0;
  EXPECT_TRUE(validate(c).empty());
  c.heartbeat_timeout_us = 5;
  EXPECT_EQ(validate(c).size(), 1u);
}

TEST(CanConfig, CounterDeltaMustFitTheCounter) {
  SocketCanConfig c;
  c.max_counter_delta = 15;
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0], "hal.can.max_counter_delta = 15: must be in [1, 14] (E2E counter steps)");
}

TEST(CanConfig, ValidateOrThrowListsEveryProblem) {
  SocketCanConfig c;
  c.interface = "";
  c.max_frames_per_read = 1;
  try {
    validate_or_throw(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("hal.can.interface = ''"), std::string::npos) << msg;
    EXPECT_NE(msg.find("hal.can.max_frames_per_read = 1: must be in [8, 4096] frames"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace cncfnn::hal
