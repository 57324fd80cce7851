#pragma once
// The force input pins of the daemon's HAL component (docs/linuxcnc.md,
// "Force from HAL pins"): three forces and two optional freshness signals,
// as slots in HAL shared memory like the CNC pins (linuxcnc_pins.hpp), so
// reading them in the cycle is plain loads and the source is tested without
// LinuxCNC.

#include <cstdint>

#include "hal/linuxcnc_pins.hpp"

namespace cncfnn::hal::linuxcnc {

struct ForcePins {
  PinRef<double> force_x;        ///< <- the I/O card's channel, newtons
  PinRef<double> force_y;
  PinRef<double> force_z;
  PinRef<bool> force_valid;      ///< <- the card's or amplifier's "ok"; TRUE while unconnected
  PinRef<std::int32_t> force_seq;  ///< <- a counter the reader steps per sample; watched when a timeout is set

  [[nodiscard]] bool complete() const noexcept {
    return force_x.valid() && force_y.valid() && force_z.valid() && force_valid.valid() && force_seq.valid();
  }
};

/// Force pin memory outside HAL, for tests.
struct ForcePinStorage {
  double force_x = 0.0;
  double force_y = 0.0;
  double force_z = 0.0;
  bool force_valid = true;
  std::int32_t force_seq = 0;

  ForcePinStorage() = default;
  ForcePinStorage(const ForcePinStorage&) = delete;  // the slots point into this object
  ForcePinStorage& operator=(const ForcePinStorage&) = delete;

  [[nodiscard]] ForcePins pins() noexcept {
    return ForcePins{PinRef<double>(&slots_.force_x), PinRef<double>(&slots_.force_y),
                     PinRef<double>(&slots_.force_z), PinRef<bool>(&slots_.force_valid),
                     PinRef<std::int32_t>(&slots_.force_seq)};
  }

 private:
  struct Slots {
    volatile double* volatile force_x;
    volatile double* volatile force_y;
    volatile double* volatile force_z;
    volatile bool* volatile force_valid;
    volatile std::int32_t* volatile force_seq;
  };
  Slots slots_{&force_x, &force_y, &force_z, &force_valid, &force_seq};
};

/// Where the force pins come from: the HAL component on a machine
/// (linuxcnc_hal_component.hpp), ForcePinStorage in tests. Start-up only; may throw.
class ForcePinProvider {
 public:
  virtual ~ForcePinProvider() = default;
  /// The force pins of component `name`, created and ready (hal_ready).
  virtual ForcePins create_force(const char* name) = 0;
};

}  // namespace cncfnn::hal::linuxcnc
