#include "hal/can_heartbeat.hpp"

namespace cncfnn::hal {

std::uint32_t accept_heartbeat(const can::Frame& f, std::uint32_t node, std::int64_t now_ns, CanRxStream& stream,
                               CanBusState& bus, SocketCanStats& stats, bool& node_fault) noexcept {
  can::HeartbeatPayload p;
  std::uint8_t counter = 0;
  const can::DecodeError e = can::decode_heartbeat(f, p, counter);
  if (e != can::DecodeError::kNone) {
    ++stats.rejected[static_cast<std::size_t>(e)];
    return fault_flag_for(e);
  }
  if (p.node_id != node) {
    ++stats.wrong_node;
    return kSensorFaultFrame;
  }
  if (const std::uint32_t seq = stream.accept(counter, stats); seq != 0) return seq;
  bus.on_valid_frame();
  stream.mark_fresh(now_ns);
  ++stats.frames_accepted;
  node_fault = (p.state == can::NodeState::kFault);
  return 0;
}

}  // namespace cncfnn::hal
