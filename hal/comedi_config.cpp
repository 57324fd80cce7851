#include "hal/comedi_config.hpp"

#include <cmath>
#include <stdexcept>


namespace cncfnn::hal {
namespace {

constexpr const char* kAxisNames[kComediAxes] = {"x", "y", "z"};
constexpr int kMaxChannel = 255;  // comedi packs the channel into 16 bits; no card has more than 256 AI
constexpr double kMinScanRateHz = 10.0;
constexpr double kMaxScanRateHz = 200'000.0;
constexpr double kMaxNPerV = 1e6;

std::string number(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::size_t ComediConfig::wired_channels() const noexcept {
  std::size_t n = 0;
  for (int ch : channel) n += ch != kComediNoChannel;
  return n;
}

std::vector<std::string> validate(const ComediConfig& c, const std::string& prefix) {
  std::vector<std::string> p;
  auto add = [&](const std::string& key, const std::string& value, const std::string& rule) {
    p.push_back(prefix + "." + key + " = " + value + ": " + rule);
  };
  if (c.device.empty() || c.device.front() != '/') {
    add("device", "'" + c.device + "'", "must be an absolute path to a comedi device file (e.g. /dev/comedi0)");
  }
  if (c.subdevice < kComediAutoSubdevice || c.subdevice > 255) {
    add("subdevice", std::to_string(c.subdevice), "must be in [0, 255] or -1 (the first analog input)");
  }
  for (std::size_t a = 0; a < kComediAxes; ++a) {
    const int ch = c.channel[a];
    const std::string key = std::string("channel_") + kAxisNames[a];
    if (ch < kComediNoChannel || ch > kMaxChannel) {
      add(key, std::to_string(ch), "must be in [0, " + std::to_string(kMaxChannel) + "] or -1 (axis not wired)");
      continue;
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (ch != kComediNoChannel && c.channel[b] == ch) {
        add(key, std::to_string(ch),
            std::string("is also channel_") + kAxisNames[b] + ": every axis needs its own channel");
      }
    }
    const double k = c.n_per_v[a];
    if (!std::isfinite(k) || k == 0.0 || std::abs(k) > kMaxNPerV) {
      add(std::string("n_per_v_") + kAxisNames[a], number(k),
          "must be finite, non-zero and in [-1e6, 1e6] N/V (the sign turns the axis)");
    }
  }
  if (c.wired_channels() == 0) {
    add("channel_x", std::to_string(c.channel[0]), "at least one of channel_x, channel_y, channel_z must be wired");
  }
  if (c.range < 0 || c.range > 255) add("range", std::to_string(c.range), "must be in [0, 255] (a range index)");
  if (!std::isfinite(c.scan_rate_hz) || c.scan_rate_hz < kMinScanRateHz || c.scan_rate_hz > kMaxScanRateHz) {
    add("scan_rate_hz", number(c.scan_rate_hz), "must be in [10, 200000] Hz");
  }
  // A stale verdict needs at least two scan periods, or every jitter would trip it.
  const double scan_period_us = c.scan_rate_hz > 0.0 ? 1e6 / c.scan_rate_hz : 0.0;
  if (c.stale_timeout_us < 500 || c.stale_timeout_us > 1'000'000) {
    add("stale_timeout_us", std::to_string(c.stale_timeout_us), "must be in [500, 1000000] us");
  } else if (std::isfinite(scan_period_us) && static_cast<double>(c.stale_timeout_us) < 2.0 * scan_period_us) {
    add("stale_timeout_us", std::to_string(c.stale_timeout_us),
        "must be at least two scan periods (" + number(2.0 * scan_period_us) + " us at scan_rate_hz = " +
            number(c.scan_rate_hz) + ")");
  }
  if (c.buffer_kib != 0 && (c.buffer_kib < 4 || c.buffer_kib > 65'536)) {
    add("buffer_kib", std::to_string(c.buffer_kib), "must be 0 (driver default) or in [4, 65536] KiB");
  }
  return p;
}

void validate_or_throw(const ComediConfig& c, const std::string& prefix) {
  const auto problems = validate(c, prefix);
  if (problems.empty()) return;
  std::string msg = "invalid comedi configuration:";
  for (const auto& s : problems) msg += "\n  " + s;
  throw std::invalid_argument(msg);
}

}  // namespace cncfnn::hal
