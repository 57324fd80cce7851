#pragma once
// Status values and fault flags shared by every HAL backend. The loop reacts
// to these; backends never throw after activate().

#include <cstdint>

namespace cncfnn::hal {

/// Result of a read or write on the real-time path (ros2_control's return_type).
enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,         ///< data fresh and plausible as far as the backend can tell
  kStale = 1,      ///< no fresh data this period (timeout not yet reached, or reached: see flags)
  kFault = 2,      ///< data present but bad: see the fault flags
  kNotActive = 3,  ///< called outside the active state
};

/// Sensor and bus fault bits, ORed into a block's fault_flags.
enum SensorFault : std::uint32_t {
  kSensorFaultNone = 0,
  kSensorFaultStale = 1u << 0,         ///< no fresh sample within the stream timeout
  kSensorFaultNotFinite = 1u << 1,     ///< NaN or infinity in a decoded value
  kSensorFaultRail = 1u << 2,          ///< A/D code at a rail (saturated input)
  kSensorFaultWrongChannel = 1u << 3,  ///< A/D word from another channel than expected
  kSensorFaultCrc = 1u << 4,           ///< end-to-end CRC mismatch
  kSensorFaultCounter = 1u << 5,       ///< rolling counter frozen or jumped
  kSensorFaultRange = 1u << 6,         ///< decoded value outside the documented range
  kSensorFaultBusOff = 1u << 7,        ///< CAN controller bus-off
  kSensorFaultBusErrorPassive = 1u << 8,  ///< CAN controller error passive
  kSensorFaultFrame = 1u << 9,         ///< malformed frame (DLC, unknown layout)
};

}  // namespace cncfnn::hal
