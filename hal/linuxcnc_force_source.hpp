#pragma once
// `force_source: linuxcnc`: the force from input pins of the daemon's HAL
// component, for machines whose force amplifier is read by a LinuxCNC I/O
// card (docs/linuxcnc.md, "Force from HAL pins"). Pins <component>.force-x,
// -y, -z (newtons), force-valid (bit) and force-seq (s32).
//
// A HAL pin holds the last value its writer left, with no age: one sample
// per read(), stamped with the cycle time. What can be known of freshness:
//   force-valid FALSE (the card or amplifier says "not ok") -> no sample,
//     kSensorFaultRange (as a CAN node that is not ready); TRUE while unconnected;
//   force-seq unchanged for force_seq_timeout_us (when > 0) -> no sample,
//     kSensorFaultStale: the reader that steps it stopped;
//   NaN or infinity on a force pin -> no sample, kSensorFaultNotFinite.
// Without force-seq wired and watched, a reader that stopped leaves its last
// values on the pins and looks fresh (the supervisor's flatline check still
// sees a value that no longer moves).
//
// Lifecycle: configure() gets the pins (the HAL component, shared with the
// `linuxcnc` CNC interface when both are used; may throw); read() from
// activate() to deactivate(): plain loads, no call, no allocation, no lock.

#include <cstdint>
#include <memory>

#include "hal/force_source.hpp"
#include "hal/linuxcnc_config.hpp"
#include "hal/linuxcnc_force_pins.hpp"

namespace cncfnn::hal {

class LinuxCncForceSource final : public ForceSource {
 public:
  /// Throws std::invalid_argument on an invalid config or a null provider.
  LinuxCncForceSource(LinuxCncConfig config, std::unique_ptr<linuxcnc::ForcePinProvider> provider);

  void configure() override;
  void activate() override;
  void deactivate() noexcept override;
  /// kOk with one sample; kFault (no sample) on NaN/infinity or force-valid
  /// FALSE; kStale (no sample, kSensorFaultStale) when force-seq is watched
  /// and has not changed within the timeout; kNotActive outside the active state.
  Status read(std::int64_t now_ns, ForceBlock& out) noexcept override;
  [[nodiscard]] LinkCounters link_counters() const noexcept override { return counters_; }

 private:
  LinuxCncConfig config_;
  std::unique_ptr<linuxcnc::ForcePinProvider> provider_;
  linuxcnc::ForcePins pins_;
  LinkCounters counters_;
  std::int64_t seq_timeout_ns_;
  std::int32_t last_seq_ = 0;
  std::int64_t last_seq_change_ns_ = -1;  // -1: no read yet since activate()
  bool stale_ = false;
  bool configured_ = false;
  bool active_ = false;
};

}  // namespace cncfnn::hal
