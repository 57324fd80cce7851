#pragma once
// The heartbeat check both SocketCAN backends run on their peer node's
// heartbeat stream. Pure, noexcept, no allocation.

#include <cstdint>

#include "hal/can_bus_state.hpp"
#include "hal/can_protocol.hpp"
#include "hal/can_rx_stream.hpp"
#include "hal/socketcan_stats.hpp"

namespace cncfnn::hal {

/// One heartbeat frame expected from `node`: decode (CRC, length), node id,
/// counter sequence. When it passes, the stream is fresh at `now_ns`, the bus
/// is told a valid frame came and `node_fault` follows the node's reported
/// state. Returns the fault bit (0 = accepted) and counts into `stats`.
[[nodiscard]] std::uint32_t accept_heartbeat(const can::Frame& f, std::uint32_t node, std::int64_t now_ns,
                                             CanRxStream& stream, CanBusState& bus, SocketCanStats& stats,
                                             bool& node_fault) noexcept;

}  // namespace cncfnn::hal
