#pragma once
// Settings of the `comedi` force source (docs/hardware.md): which analog
// input channels of which comedi device carry the force amplifier's outputs,
// and how volts become newtons. The daemon fills this from YAML (hal.comedi);
// validate() names every problem with key, value and allowed range, so a bad
// config is rejected before the device is opened.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cncfnn::hal {

/// Comedi's analog reference (AREF_GROUND, AREF_COMMON, AREF_DIFF).
enum class ComediAnalogRef : std::uint8_t { kGround = 0, kCommon = 1, kDiff = 2 };

/// Axis order of every per-axis array: x, y, z.
inline constexpr std::size_t kComediAxes = 3;
/// A channel number meaning "this axis is not wired".
inline constexpr int kComediNoChannel = -1;
/// A subdevice number meaning "the first analog input subdevice".
inline constexpr int kComediAutoSubdevice = -1;

struct ComediConfig {
  std::string device = "/dev/comedi0";         ///< the comedi device file
  int subdevice = kComediAutoSubdevice;        ///< analog input subdevice; -1 = first AI
  std::array<int, kComediAxes> channel{0, 1, 2};  ///< AI channel per axis x/y/z; -1 = axis absent (0 N)
  int range = 0;                               ///< range index of the subdevice (comedi_board_info lists them)
  ComediAnalogRef aref = ComediAnalogRef::kGround;
  std::array<double, kComediAxes> n_per_v{500.0, 500.0, 500.0};  ///< amplifier scale per axis, N/V (sign = direction)
  double scan_rate_hz = 1000.0;                ///< scans (one sample of every channel) per second
  std::int64_t stale_timeout_us = 5000;        ///< no new scan for this long -> stale
  std::uint32_t buffer_kib = 0;                ///< kernel acquisition buffer; 0 = the driver's default
  bool calibration = true;                     ///< use comedilib's calibration where the device has one

  /// Number of wired channels (the scan length).
  [[nodiscard]] std::size_t wired_channels() const noexcept;
};

/// Every problem of `c`, one line each: "<prefix>.<key> = <value>: <rule>".
/// Empty when the config is valid.
std::vector<std::string> validate(const ComediConfig& c, const std::string& prefix = "hal.comedi");

/// Throws std::invalid_argument listing every problem, one per line.
void validate_or_throw(const ComediConfig& c, const std::string& prefix = "hal.comedi");

}  // namespace cncfnn::hal
