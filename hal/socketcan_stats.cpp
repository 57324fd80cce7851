#include "hal/socketcan_stats.hpp"

#include "hal/hal_status.hpp"

namespace cncfnn::hal {

std::uint32_t fault_flag_for(can::DecodeError e) noexcept {
  switch (e) {
    case can::DecodeError::kNone: return kSensorFaultNone;
    case can::DecodeError::kLayout: return kSensorFaultFrame;
    case can::DecodeError::kCrc: return kSensorFaultCrc;
    case can::DecodeError::kCounter: return kSensorFaultCounter;
    case can::DecodeError::kReserved: return kSensorFaultFrame;
    case can::DecodeError::kRange: return kSensorFaultRange;
  }
  return kSensorFaultFrame;
}

}  // namespace cncfnn::hal
