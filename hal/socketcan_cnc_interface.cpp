#include "hal/socketcan_cnc_interface.hpp"

#include <utility>

#include "hal/can_frame_dispatch.hpp"
#include "hal/monotonic_clock.hpp"

namespace cncfnn::hal {
namespace {

constexpr std::int64_t kNsPerUs = 1000;
constexpr std::int64_t kNsPerMs = 1000000;

}  // namespace

SocketCanCncInterface::SocketCanCncInterface(SocketCanConfig config)
    : config_((validate_or_throw(config), std::move(config))),
      status_stream_(static_cast<std::uint8_t>(config_.max_counter_delta), config_.status_timeout_us * kNsPerUs),
      heartbeat_stream_(static_cast<std::uint8_t>(config_.max_counter_delta),
                        config_.heartbeat_timeout_us * kNsPerUs) {}

void SocketCanCncInterface::configure() {
  const std::uint32_t ids[] = {config_.status_id, config_.heartbeat_id(config_.gateway_node)};
  socket_.open(config_.interface, ids, /*error_frames=*/true);
  rx_.assign(config_.max_frames_per_read, CanRxEntry{});
}

void SocketCanCncInterface::start(std::int64_t now_ns) noexcept {
  status_stream_.start(now_ns);
  heartbeat_stream_.start(now_ns);
  activated_ns_ = now_ns;
  next_heartbeat_ns_ = now_ns;
  gateway_fault_ = false;
  control_accepted_ = false;
  commanded_hold_ = false;
  active_ = true;
}

void SocketCanCncInterface::activate() {
  if (!socket_.is_open()) configure();
  (void)socket_.drain();
  start(monotonic_ns());
}

void SocketCanCncInterface::activate_without_socket(std::int64_t now_ns) noexcept { start(now_ns); }

void SocketCanCncInterface::deactivate() noexcept {
  if (active_ && socket_.is_open()) {
    can::Frame frames[2];
    const std::size_t n = build_hand_back_frames(monotonic_ns(), frames);
    for (std::size_t i = 0; i < n; ++i) {
      if (socket_.send(frames[i])) {
        ++stats_.tx_ok;
      } else {
        ++stats_.tx_failed;
      }
    }
  }
  active_ = false;
}

std::size_t SocketCanCncInterface::build_hand_back_frames(std::int64_t now_ns, std::span<can::Frame, 2> out) noexcept {
  // Override back to the panel; a hold we requested is not ours to release.
  return build_frames(now_ns, OverrideCommand{100, commanded_hold_}, /*control_active=*/false, out);
}

std::size_t SocketCanCncInterface::build_frames(std::int64_t now_ns, const OverrideCommand& cmd,
                                                bool control_active, std::span<can::Frame, 2> out) noexcept {
  std::int32_t pct = cmd.override_pct;
  if (pct < 0) pct = 0;
  if (pct > can::kOverrideMaxPct) pct = can::kOverrideMaxPct;
  out[0] = can::encode_override(config_.override_id, tx_counter_,
                                {static_cast<std::uint8_t>(pct), cmd.feed_hold, control_active});
  tx_counter_ = can::next_counter(tx_counter_);
  if (control_active) commanded_hold_ = cmd.feed_hold;
  if (now_ns < next_heartbeat_ns_) return 1;
  next_heartbeat_ns_ = now_ns + config_.heartbeat_period_us * kNsPerUs;
  const auto uptime_ms = static_cast<std::uint32_t>((now_ns - activated_ns_) / kNsPerMs);
  out[1] = can::encode_heartbeat(config_.heartbeat_id(config_.daemon_node), heartbeat_counter_,
                                 {can::NodeState::kOperational, static_cast<std::uint8_t>(config_.daemon_node),
                                  uptime_ms});
  heartbeat_counter_ = can::next_counter(heartbeat_counter_);
  return 2;
}

Status SocketCanCncInterface::write(std::int64_t now_ns, const OverrideCommand& cmd) noexcept {
  if (!active_ || !socket_.is_open()) return Status::kNotActive;
  can::Frame frames[2];
  const std::size_t n = build_frames(now_ns, cmd, /*control_active=*/true, frames);
  bool ok = cmd.override_pct >= 0 && cmd.override_pct <= can::kOverrideMaxPct;
  for (std::size_t i = 0; i < n; ++i) {
    if (socket_.send(frames[i])) {
      ++stats_.tx_ok;
    } else {
      ++stats_.tx_failed;
      ok = false;
    }
  }
  return ok ? Status::kOk : Status::kFault;
}

Status SocketCanCncInterface::read(std::int64_t now_ns, CncState& out) noexcept {
  if (!active_ || !socket_.is_open()) return Status::kNotActive;
  return process(receive_frames(socket_, rx_, stats_), now_ns, out);
}

Status SocketCanCncInterface::process(std::span<const CanRxEntry> frames, std::int64_t now_ns,
                                      CncState& out) noexcept {
  if (!active_) return Status::kNotActive;
  const CanNodeStreams streams{config_.status_id, config_.gateway_node, config_.heartbeat_id(config_.gateway_node),
                               status_stream_, heartbeat_stream_, bus_, stats_, gateway_fault_};
  const std::uint32_t flags = dispatch_frames(frames, now_ns, streams,
                                              [&](const can::Frame& f) { return handle_status(f, now_ns, out); });
  last_flags_ = flags;
  if (flags & kSensorFaultStale) return Status::kStale;
  return flags != 0 ? Status::kFault : Status::kOk;
}

std::uint32_t SocketCanCncInterface::handle_status(const can::Frame& f, std::int64_t now_ns,
                                                   CncState& out) noexcept {
  can::StatusPayload p;
  std::uint8_t counter = 0;
  const can::DecodeError e = can::decode_status(f, p, counter);
  if (e != can::DecodeError::kNone) {
    ++stats_.rejected[static_cast<std::size_t>(e)];
    return fault_flag_for(e);
  }
  if (const std::uint32_t seq = status_stream_.accept(counter, stats_); seq != 0) return seq;
  bus_.on_valid_frame();
  status_stream_.mark_fresh(now_ns);
  ++stats_.frames_accepted;
  out.applied_override_pct = p.applied_override_pct;
  out.actual_feed_mm_per_min = p.actual_feed_mm_per_min;
  out.programmed_feed_mm_per_min = p.programmed_feed_mm_per_min;
  out.feed_hold = p.feed_hold;
  out.cycle_running = p.cycle_running;
  out.tool_number = p.tool_number;  // 0: the gateway does not report it (unknown)
  out.t_ns = now_ns;
  control_accepted_ = p.control_accepted;
  return 0;
}


}  // namespace cncfnn::hal
