// ComediConfig validation: every problem named with key, value and allowed
// range; and the same messages through cncfnnd's YAML loader (hal.comedi).

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "config/config_error.hpp"
#include "daemon/daemon_config.hpp"
#include "hal/comedi_config.hpp"

namespace cncfnn::hal {
namespace {

TEST(ComediConfig, DefaultsAreValid) {
  EXPECT_TRUE(validate(ComediConfig{}).empty());
  EXPECT_EQ(ComediConfig{}.wired_channels(), 3u);
}

TEST(ComediConfig, RelativeDeviceIsRejected) {
  ComediConfig c;
  c.device = "comedi0";
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0],
            "hal.comedi.device = 'comedi0': must be an absolute path to a comedi device file (e.g. /dev/comedi0)");
}

TEST(ComediConfig, SubdeviceBelowAutoIsRejected) {
  ComediConfig c;
  c.subdevice = -2;
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0], "hal.comedi.subdevice = -2: must be in [0, 255] or -1 (the first analog input)");
}

TEST(ComediConfig, ChannelOutOfRangeAndSharedChannelAreRejected) {
  ComediConfig c;
  c.channel = {0, 256, 0};
  const auto p = validate(c);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "hal.comedi.channel_y = 256: must be in [0, 255] or -1 (axis not wired)");
  EXPECT_EQ(p[1], "hal.comedi.channel_z = 0: is also channel_x: every axis needs its own channel");
}

TEST(ComediConfig, AbsentAxesAreAllowedButNotAllOfThem) {
  ComediConfig c;
  c.channel = {-1, -1, 4};
  EXPECT_TRUE(validate(c).empty());
  EXPECT_EQ(c.wired_channels(), 1u);
  c.channel = {-1, -1, -1};
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0],
            "hal.comedi.channel_x = -1: at least one of channel_x, channel_y, channel_z must be wired");
}

TEST(ComediConfig, ZeroOrInfiniteScaleIsRejected) {
  ComediConfig c;
  c.n_per_v = {500.0, 0.0, 1e7};
  const auto p = validate(c);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "hal.comedi.n_per_v_y = 0: must be finite, non-zero and in [-1e6, 1e6] N/V (the sign turns the axis)");
  EXPECT_EQ(p[1],
            "hal.comedi.n_per_v_z = 10000000: must be finite, non-zero and in [-1e6, 1e6] N/V (the sign turns the axis)");
  c.n_per_v = {-500.0, 500.0, 500.0};  // a reversed axis is fine
  EXPECT_TRUE(validate(c).empty());
}

TEST(ComediConfig, ScanRateRangeAndBufferAreChecked) {
  ComediConfig c;
  c.scan_rate_hz = 5.0;
  c.stale_timeout_us = 1'000'000;
  c.range = 300;
  c.buffer_kib = 2;
  const auto p = validate(c);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], "hal.comedi.range = 300: must be in [0, 255] (a range index)");
  EXPECT_EQ(p[1], "hal.comedi.scan_rate_hz = 5: must be in [10, 200000] Hz");
  EXPECT_EQ(p[2], "hal.comedi.buffer_kib = 2: must be 0 (driver default) or in [4, 65536] KiB");
}

TEST(ComediConfig, StaleTimeoutMustCoverTwoScanPeriods) {
  ComediConfig c;
  c.scan_rate_hz = 200.0;  // 5 ms per scan
  c.stale_timeout_us = 5000;
  ASSERT_EQ(validate(c).size(), 1u);
  EXPECT_EQ(validate(c)[0],
            "hal.comedi.stale_timeout_us = 5000: must be at least two scan periods (10000 us at scan_rate_hz = 200)");
  c.stale_timeout_us = 10000;
  EXPECT_TRUE(validate(c).empty());
}

TEST(ComediConfig, ValidateOrThrowListsEveryProblem) {
  ComediConfig c;
  c.device = "";
  c.range = -1;
  try {
    validate_or_throw(c);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("invalid comedi configuration:"), std::string::npos) << m;
    EXPECT_NE(m.find("\n  hal.comedi.device = '': "), std::string::npos) << m;
    EXPECT_NE(m.find("\n  hal.comedi.range = -1: "), std::string::npos) << m;
  }
}

TEST(ComediConfig, DaemonLoaderReadsTheSectionAndNamesFileKeyAndRule) {
  const auto c = daemon::load_daemon_config_from_string(
      "hal:\n  force_source: comedi\n  comedi:\n    device: /dev/comedi3\n    channel_y: -1\n    aref: diff\n"
      "    n_per_v_x: -250\n    scan_rate_hz: 2000\n",
      "t.yaml");
  EXPECT_EQ(c.hal.force_source, daemon::ForceBackend::kComedi);
  EXPECT_EQ(c.hal.comedi.device, "/dev/comedi3");
  EXPECT_EQ(c.hal.comedi.channel[1], kComediNoChannel);
  EXPECT_EQ(c.hal.comedi.aref, ComediAnalogRef::kDiff);
  EXPECT_DOUBLE_EQ(c.hal.comedi.n_per_v[0], -250.0);
  EXPECT_DOUBLE_EQ(c.hal.comedi.scan_rate_hz, 2000.0);
  try {
    (void)daemon::load_daemon_config_from_string("hal:\n  comedi:\n    channel_x: 1\n    channel_y: 1\n", "t.yaml");
    FAIL() << "no exception";
  } catch (const config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t.yaml:4"), std::string::npos) << m;
    EXPECT_NE(m.find("hal.comedi.channel_y = 1: is also channel_x: every axis needs its own channel"),
              std::string::npos)
        << m;
  }
  try {
    (void)daemon::load_daemon_config_from_string("hal:\n  comedi:\n    aref: floating\n", "t.yaml");
    FAIL() << "no exception";
  } catch (const config::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("aref"), std::string::npos) << m;
    EXPECT_NE(m.find("diff"), std::string::npos) << m;  // the allowed names
  }
}

}  // namespace
}  // namespace cncfnn::hal
