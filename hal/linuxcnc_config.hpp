#pragma once
// Settings of the `linuxcnc` CNC backend (docs/linuxcnc.md). The daemon fills
// this from YAML (hal.linuxcnc); validate() names key, value and rule.

#include <cstdint>
#include <string>
#include <vector>

#include "hal/linuxcnc_pin_mapping.hpp"

namespace cncfnn::hal {

struct LinuxCncConfig {
  std::string component = "cncfnn";  ///< HAL component name: pins are <component>.adaptive-feed, ...
  linuxcnc::LinearUnits linear_units = linuxcnc::LinearUnits::kMm;  ///< the INI's [TRAJ]LINEAR_UNITS
  /// `force_source: linuxcnc`: <component>.force-seq unchanged this long = stale; 0 = not watched.
  std::int64_t force_seq_timeout_us = 0;
};

/// Longest accepted force_seq_timeout_us (10 s).
inline constexpr std::int64_t kMaxLinuxCncForceSeqTimeoutUs = 10'000'000;

/// Longest component name that leaves room for ".adaptive-enable" in HAL_NAME_LEN (47).
inline constexpr std::size_t kMaxLinuxCncComponentName = 30;

/// Every problem of `c`, one line each: "<prefix>.<key> = <value>: <rule>".
std::vector<std::string> validate(const LinuxCncConfig& c, const std::string& prefix = "hal.linuxcnc");
/// Throws std::invalid_argument listing every problem.
void validate_or_throw(const LinuxCncConfig& c, const std::string& prefix = "hal.linuxcnc");

}  // namespace cncfnn::hal
