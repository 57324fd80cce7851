#pragma once
// The daemon's userspace HAL component (LinuxCNC's hal.h, ULAPI): hal_init,
// one hal_pin_*_new per pin, hal_ready, all at start-up; hal_exit in the
// destructor. Built only where linuxcnc-uspace-dev is installed
// (CNCFNN_WITH_LINUXCNC). The pins' memory is HAL shared memory, so the
// LinuxCNC run-time (rtapi_app) must be up before the daemon starts.
//
// One component per daemon: the CNC pins, the force pins, or both
// (`hal.cnc` and `hal.force_source` both `linuxcnc`). hal_ready closes the
// component to new pins, so the first create() makes every group it was
// built with; the second user gets the pins already made.

#include <memory>
#include <string>

#include "hal/linuxcnc_force_pins.hpp"
#include "hal/linuxcnc_pins.hpp"

namespace cncfnn::hal::linuxcnc {

/// Which pins the component carries.
struct PinGroups {
  bool cnc = true;     ///< adaptive-feed, feed-hold, ... (linuxcnc_pins.hpp)
  bool force = false;  ///< force-x/y/z, force-valid, force-seq (linuxcnc_force_pins.hpp)
};

class HalComponent final : public PinProvider, public ForcePinProvider {
 public:
  explicit HalComponent(PinGroups groups = {}) : groups_(groups) {}
  HalComponent(const HalComponent&) = delete;
  HalComponent& operator=(const HalComponent&) = delete;
  ~HalComponent() override;

  /// Throws std::runtime_error naming the call and the component on failure
  /// (the component is removed again), and when HAL has no
  /// motion.adaptive-feed: hal_init alone does not prove LinuxCNC is running.
  /// std::logic_error when the group was not asked for or the name differs.
  Pins create(const char* name) override;
  ForcePins create_force(const char* name) override;

 private:
  void make(const char* name);

  PinGroups groups_;
  std::string name_;
  Pins cnc_;
  ForcePins force_;
  int comp_id_ = -1;
};

/// One HalComponent handed to both backends (each owns its provider).
class SharedPins final : public PinProvider, public ForcePinProvider {
 public:
  explicit SharedPins(std::shared_ptr<HalComponent> c) : c_(std::move(c)) {}
  Pins create(const char* name) override { return c_->create(name); }
  ForcePins create_force(const char* name) override { return c_->create_force(name); }

 private:
  std::shared_ptr<HalComponent> c_;
};

}  // namespace cncfnn::hal::linuxcnc
