#include "hal/can_protocol.hpp"

#include <cmath>

namespace cncfnn::hal::can {
namespace {

constexpr std::uint8_t kCounterMask = 0x0F;
constexpr std::uint8_t kPolynomial = 0x1D;

// Byte 1 flag bits above the counter nibble, per frame type.
constexpr std::uint8_t kForceOverloadBit = 0x10;
constexpr std::uint8_t kForceResetBit = 0x20;
constexpr std::uint8_t kForceReservedBits = 0xC0;
constexpr std::uint8_t kOverrideFeedHoldBit = 0x10;
constexpr std::uint8_t kOverrideActiveBit = 0x20;
constexpr std::uint8_t kOverrideReservedBits = 0xC0;
constexpr std::uint8_t kStatusFeedHoldBit = 0x10;
constexpr std::uint8_t kStatusCycleBit = 0x20;
constexpr std::uint8_t kStatusAcceptedBit = 0x40;
constexpr std::uint8_t kStatusReservedBits = 0x80;
constexpr std::uint8_t kHeartbeatReservedBits = 0xF0;

void put_u16(std::array<std::uint8_t, 8>& d, std::size_t at, std::uint16_t v) noexcept {
  d[at] = static_cast<std::uint8_t>(v & 0xFFu);
  d[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get_u16(const std::array<std::uint8_t, 8>& d, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(d[at] | (d[at + 1] << 8));
}
void put_i16(std::array<std::uint8_t, 8>& d, std::size_t at, std::int16_t v) noexcept {
  put_u16(d, at, static_cast<std::uint16_t>(v));
}
std::int16_t get_i16(const std::array<std::uint8_t, 8>& d, std::size_t at) noexcept {
  return static_cast<std::int16_t>(get_u16(d, at));
}

std::int16_t force_to_raw(double force_n) noexcept {
  if (std::isnan(force_n)) return kForceNotAvailable;
  const double scaled = std::round(force_n / kForceLsbN);
  if (scaled >= 32767.0) return 32767;
  if (scaled <= -32767.0) return -32767;  // -32768 is reserved for "not available"
  return static_cast<std::int16_t>(scaled);
}

bool force_in_range(std::int16_t raw, double min_n, double max_n) noexcept {
  if (raw == kForceNotAvailable) return false;
  const double f = raw * kForceLsbN;
  return f >= min_n && f <= max_n;
}

Frame start_frame(std::uint32_t id, std::uint8_t counter) noexcept {
  Frame f;
  f.id = id;
  f.dlc = kDlc;
  f.data[1] = static_cast<std::uint8_t>(counter % kCounterModulo);
  return f;
}

// Checks shared by every decoder; on success returns the counter in `counter`.
DecodeError check_envelope(const Frame& f, std::uint16_t data_id, std::uint8_t& counter) noexcept {
  if (f.extended || f.remote || f.dlc != kDlc) return DecodeError::kLayout;
  if (e2e_p1_crc(data_id, f.data) != f.data[0]) return DecodeError::kCrc;
  const std::uint8_t c = f.data[1] & kCounterMask;
  if (c >= kCounterModulo) return DecodeError::kCounter;
  counter = c;
  return DecodeError::kNone;
}

}  // namespace

const char* to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::kNone: return "none";
    case DecodeError::kLayout: return "layout";
    case DecodeError::kCrc: return "crc";
    case DecodeError::kCounter: return "counter";
    case DecodeError::kReserved: return "reserved";
    case DecodeError::kRange: return "range";
  }
  return "unknown";
}

std::uint8_t crc8_j1850_update(std::uint8_t crc, std::span<const std::uint8_t> bytes) noexcept {
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80u) ? static_cast<std::uint8_t>((crc << 1) ^ kPolynomial)
                          : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return crc;
}

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept {
  return static_cast<std::uint8_t>(crc8_j1850_update(0xFF, bytes) ^ 0xFFu);
}

std::uint8_t e2e_p1_crc(std::uint16_t data_id, const std::array<std::uint8_t, 8>& data) noexcept {
  // AUTOSAR's chained Crc_CalculateCRC8 calls with start value 0xFF and the
  // final XOR 0xFF cancel out: plain init 0x00, no final XOR.
  const std::array<std::uint8_t, 2> id_bytes{static_cast<std::uint8_t>(data_id & 0xFFu),
                                             static_cast<std::uint8_t>(data_id >> 8)};
  const std::uint8_t crc = crc8_j1850_update(0x00, id_bytes);
  return crc8_j1850_update(crc, std::span<const std::uint8_t>(data).subspan(1));
}

void reseal(Frame& f, std::uint16_t data_id) noexcept { f.data[0] = e2e_p1_crc(data_id, f.data); }

Frame encode_force(std::uint32_t id, std::uint8_t counter, const ForcePayload& p) noexcept {
  Frame f = start_frame(id, counter);
  if (p.amplifier_overload) f.data[1] |= kForceOverloadBit;
  if (p.amplifier_reset) f.data[1] |= kForceResetBit;
  put_i16(f.data, 2, force_to_raw(p.fx_n));
  put_i16(f.data, 4, force_to_raw(p.fy_n));
  put_i16(f.data, 6, force_to_raw(p.fz_n));
  reseal(f, kDataIdForce);
  return f;
}

Frame encode_override(std::uint32_t id, std::uint8_t counter, const OverridePayload& p) noexcept {
  Frame f = start_frame(id, counter);
  if (p.feed_hold) f.data[1] |= kOverrideFeedHoldBit;
  if (p.control_active) f.data[1] |= kOverrideActiveBit;
  f.data[2] = p.override_pct;
  reseal(f, kDataIdOverride);
  return f;
}

Frame encode_status(std::uint32_t id, std::uint8_t counter, const StatusPayload& p) noexcept {
  Frame f = start_frame(id, counter);
  if (p.feed_hold) f.data[1] |= kStatusFeedHoldBit;
  if (p.cycle_running) f.data[1] |= kStatusCycleBit;
  if (p.control_accepted) f.data[1] |= kStatusAcceptedBit;
  f.data[2] = p.applied_override_pct;
  put_u16(f.data, 3, p.actual_feed_mm_per_min);
  put_u16(f.data, 5, p.programmed_feed_mm_per_min);
  f.data[7] = p.tool_number;
  reseal(f, kDataIdStatus);
  return f;
}

Frame encode_heartbeat(std::uint32_t id, std::uint8_t counter, const HeartbeatPayload& p) noexcept {
  Frame f = start_frame(id, counter);
  f.data[2] = static_cast<std::uint8_t>(p.state);
  f.data[3] = p.node_id;
  f.data[4] = static_cast<std::uint8_t>(p.uptime_ms & 0xFFu);
  f.data[5] = static_cast<std::uint8_t>((p.uptime_ms >> 8) & 0xFFu);
  f.data[6] = static_cast<std::uint8_t>((p.uptime_ms >> 16) & 0xFFu);
  f.data[7] = static_cast<std::uint8_t>(p.uptime_ms >> 24);
  reseal(f, kDataIdHeartbeat);
  return f;
}

DecodeError decode_force(const Frame& f, ForcePayload& out, std::uint8_t& counter) noexcept {
  std::uint8_t c = 0;
  if (const DecodeError e = check_envelope(f, kDataIdForce, c); e != DecodeError::kNone) return e;
  if (f.data[1] & kForceReservedBits) return DecodeError::kReserved;
  const std::int16_t fx = get_i16(f.data, 2);
  const std::int16_t fy = get_i16(f.data, 4);
  const std::int16_t fz = get_i16(f.data, 6);
  if (!force_in_range(fx, kForceXyMinN, kForceXyMaxN) ||
      !force_in_range(fy, kForceXyMinN, kForceXyMaxN) ||
      !force_in_range(fz, kForceZMinN, kForceZMaxN)) {
    return DecodeError::kRange;
  }
  out.fx_n = fx * kForceLsbN;
  out.fy_n = fy * kForceLsbN;
  out.fz_n = fz * kForceLsbN;
  out.amplifier_overload = (f.data[1] & kForceOverloadBit) != 0;
  out.amplifier_reset = (f.data[1] & kForceResetBit) != 0;
  counter = c;
  return DecodeError::kNone;
}

DecodeError decode_override(const Frame& f, OverridePayload& out, std::uint8_t& counter) noexcept {
  std::uint8_t c = 0;
  if (const DecodeError e = check_envelope(f, kDataIdOverride, c); e != DecodeError::kNone) return e;
  if (f.data[1] & kOverrideReservedBits) return DecodeError::kReserved;
  for (std::size_t i = 3; i < kDlc; ++i) {
    if (f.data[i] != 0) return DecodeError::kReserved;
  }
  if (f.data[2] > kOverrideMaxPct) return DecodeError::kRange;
  out.override_pct = f.data[2];
  out.feed_hold = (f.data[1] & kOverrideFeedHoldBit) != 0;
  out.control_active = (f.data[1] & kOverrideActiveBit) != 0;
  counter = c;
  return DecodeError::kNone;
}

DecodeError decode_status(const Frame& f, StatusPayload& out, std::uint8_t& counter) noexcept {
  std::uint8_t c = 0;
  if (const DecodeError e = check_envelope(f, kDataIdStatus, c); e != DecodeError::kNone) return e;
  if (f.data[1] & kStatusReservedBits) return DecodeError::kReserved;
  const std::uint16_t actual = get_u16(f.data, 3);
  const std::uint16_t programmed = get_u16(f.data, 5);
  if (f.data[2] > kOverrideMaxPct || actual > kFeedMaxMmPerMin || programmed > kFeedMaxMmPerMin) {
    return DecodeError::kRange;
  }
  out.applied_override_pct = f.data[2];
  out.actual_feed_mm_per_min = actual;
  out.programmed_feed_mm_per_min = programmed;
  out.feed_hold = (f.data[1] & kStatusFeedHoldBit) != 0;
  out.cycle_running = (f.data[1] & kStatusCycleBit) != 0;
  out.control_accepted = (f.data[1] & kStatusAcceptedBit) != 0;
  out.tool_number = f.data[7];
  counter = c;
  return DecodeError::kNone;
}

DecodeError decode_heartbeat(const Frame& f, HeartbeatPayload& out, std::uint8_t& counter) noexcept {
  std::uint8_t c = 0;
  if (const DecodeError e = check_envelope(f, kDataIdHeartbeat, c); e != DecodeError::kNone) return e;
  if (f.data[1] & kHeartbeatReservedBits) return DecodeError::kReserved;
  if (f.data[2] > static_cast<std::uint8_t>(NodeState::kFault)) return DecodeError::kReserved;
  out.state = static_cast<NodeState>(f.data[2]);
  out.node_id = f.data[3];
  out.uptime_ms = static_cast<std::uint32_t>(f.data[4]) | (static_cast<std::uint32_t>(f.data[5]) << 8) |
                  (static_cast<std::uint32_t>(f.data[6]) << 16) |
                  (static_cast<std::uint32_t>(f.data[7]) << 24);
  counter = c;
  return DecodeError::kNone;
}

CounterCheck::CounterCheck(std::uint8_t max_delta) noexcept
    : max_delta_(max_delta < 1 ? 1 : (max_delta > kCounterModulo - 1 ? kCounterModulo - 1 : max_delta)) {}

CounterVerdict CounterCheck::check(std::uint8_t counter) noexcept {
  last_lost_ = 0;
  if (!has_reference_) {
    has_reference_ = true;
    last_ = counter;
    return CounterVerdict::kInitial;
  }
  const auto delta = static_cast<std::uint8_t>((counter + kCounterModulo - last_) % kCounterModulo);
  if (delta == 0) return CounterVerdict::kRepeated;
  last_ = counter;
  if (delta == 1) return CounterVerdict::kOk;
  if (delta <= max_delta_) {
    last_lost_ = static_cast<std::uint8_t>(delta - 1);
    return CounterVerdict::kOkLost;
  }
  return CounterVerdict::kJumped;
}

}  // namespace cncfnn::hal::can
