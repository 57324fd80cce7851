#include "hal/can_bus_state.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

#include "hal/hal_status.hpp"

namespace cncfnn::hal {

void CanBusState::on_error_frame(std::uint32_t can_id, const std::array<std::uint8_t, 8>& data) noexcept {
  ++error_frames_;
  const bool was_faulted = bus_off_ || error_passive_;
  if (can_id & CAN_ERR_BUSOFF) {
    if (!bus_off_) ++bus_off_events_;
    bus_off_ = true;
  }
  if (can_id & CAN_ERR_CRTL) {
    const std::uint8_t ctrl = data[1];
    if (ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      if (!error_passive_) ++error_passive_events_;
      error_passive_ = true;
    }
    if (ctrl & CAN_ERR_CRTL_ACTIVE) error_passive_ = false;
  }
  if (can_id & CAN_ERR_RESTARTED) {
    bus_off_ = false;
    error_passive_ = false;
  }
  if (was_faulted && !bus_off_ && !error_passive_) ++recoveries_;
}

void CanBusState::on_valid_frame() noexcept {
  if (bus_off_ || error_passive_) ++recoveries_;
  bus_off_ = false;
  error_passive_ = false;
}

std::uint32_t CanBusState::fault_flags() const noexcept {
  std::uint32_t f = 0;
  if (bus_off_) f |= kSensorFaultBusOff;
  if (error_passive_) f |= kSensorFaultBusErrorPassive;
  return f;
}

}  // namespace cncfnn::hal
