#pragma once
// The cncfnn CAN protocol (docs/can-protocol.md): frame layouts, end-to-end
// protection (AUTOSAR E2E profile 1, variant 1A: CRC-8 SAE J1850 polynomial over
// the 16-bit Data ID and the payload, 4-bit rolling counter 0..14) and range
// checks. Pure functions on plain bytes: no socket, no Linux header, no
// allocation, nothing throws. Encoding and decoding live here and only here.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace cncfnn::hal::can {

/// A classic CAN 2.0 frame as bytes, independent of <linux/can.h>.
struct Frame {
  std::uint32_t id = 0;     ///< 11-bit standard identifier
  std::uint8_t dlc = 0;     ///< data length code, 0..8
  bool extended = false;    ///< 29-bit identifier (never used by this protocol)
  bool remote = false;      ///< remote transmission request (never used)
  std::array<std::uint8_t, 8> data{};
};

// ---------------------------------------------------------------- constants
inline constexpr std::uint8_t kDlc = 8;             ///< every frame of the protocol
inline constexpr std::uint8_t kCounterModulo = 15;  ///< E2E P1: counter 0..14, 15 invalid

/// Data IDs: enter the CRC, never sent (masquerade protection, E2E P1 "BOTH").
inline constexpr std::uint16_t kDataIdForce = 0x0C10;
inline constexpr std::uint16_t kDataIdOverride = 0x0C20;
inline constexpr std::uint16_t kDataIdStatus = 0x0C30;
inline constexpr std::uint16_t kDataIdHeartbeat = 0x0C70;

/// Default identifiers (configurable, hal/socketcan_config.hpp).
inline constexpr std::uint32_t kDefaultForceId = 0x110;
inline constexpr std::uint32_t kDefaultOverrideId = 0x120;
inline constexpr std::uint32_t kDefaultStatusId = 0x130;
inline constexpr std::uint32_t kDefaultHeartbeatBaseId = 0x700;  ///< + node id
inline constexpr std::uint8_t kNodeDaemon = 0x01;
inline constexpr std::uint8_t kNodeDynamometer = 0x10;
inline constexpr std::uint8_t kNodeGateway = 0x20;

/// Force scaling and the documented range (Kistler 9257A measuring range).
inline constexpr double kForceLsbN = 0.5;
inline constexpr std::int16_t kForceNotAvailable = INT16_MIN;  ///< raw 0x8000
inline constexpr double kForceXyMinN = -5000.0;
inline constexpr double kForceXyMaxN = 5000.0;
inline constexpr double kForceZMinN = -5000.0;
inline constexpr double kForceZMaxN = 10000.0;

inline constexpr std::uint8_t kOverrideMaxPct = 254;  ///< FANUC G012 range 0..254
inline constexpr std::uint16_t kFeedMaxMmPerMin = 60000;

// ------------------------------------------------------------ payload types
/// Dynamometer node -> daemon, one sample per frame.
struct ForcePayload {
  double fx_n = 0.0;
  double fy_n = 0.0;
  double fz_n = 0.0;
  bool amplifier_overload = false;  ///< charge amplifier input saturated
  bool amplifier_reset = false;     ///< amplifier in reset (not in operate)
};

/// Daemon -> FANUC gateway, every loop period.
struct OverridePayload {
  std::uint8_t override_pct = 100;  ///< 0..254
  bool feed_hold = false;           ///< request feed hold (*SP)
  bool control_active = false;      ///< adaptive control in charge (else panel override)
};

/// FANUC gateway -> daemon, at the gateway's PMC scan rate.
struct StatusPayload {
  std::uint8_t applied_override_pct = 100;
  std::uint16_t actual_feed_mm_per_min = 0;
  std::uint16_t programmed_feed_mm_per_min = 0;
  bool feed_hold = false;
  bool cycle_running = false;
  bool control_accepted = false;  ///< the gateway applies our override commands
  std::uint8_t tool_number = 0;   ///< the active tool (T word) 1..255; 0 = not reported (byte 7 of gateways before it)
};

enum class NodeState : std::uint8_t { kBoot = 0, kOperational = 1, kFault = 2 };

/// Every node, 10 Hz, at kDefaultHeartbeatBaseId + node id.
struct HeartbeatPayload {
  NodeState state = NodeState::kOperational;
  std::uint8_t node_id = 0;
  std::uint32_t uptime_ms = 0;
};

// ------------------------------------------------------------------- errors
/// Why a frame was rejected, in the order the decoder checks.
enum class DecodeError : std::uint8_t {
  kNone = 0,
  kLayout,    ///< extended/remote frame or DLC != 8
  kCrc,       ///< E2E CRC mismatch
  kCounter,   ///< counter value 15 (invalid in E2E P1)
  kReserved,  ///< a reserved bit or byte is not zero, or an unknown enum value
  kRange,     ///< a value outside its documented range, or "not available"
};
inline constexpr std::size_t kDecodeErrorCount = 6;

const char* to_string(DecodeError e) noexcept;

// ---------------------------------------------------------------------- CRC
/// CRC-8 with the SAE J1850 polynomial 0x1D (MSB first), from `init`, no final XOR.
std::uint8_t crc8_j1850_update(std::uint8_t crc, std::span<const std::uint8_t> bytes) noexcept;

/// The catalogue CRC-8/SAE-J1850 (init 0xFF, final XOR 0xFF).
std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) noexcept;

/// E2E profile 1A CRC of an 8-byte payload: over Data ID low byte, high byte,
/// then bytes 1..7 (byte 0 holds the CRC); effective init 0x00, no final XOR.
std::uint8_t e2e_p1_crc(std::uint16_t data_id, const std::array<std::uint8_t, 8>& data) noexcept;

// ---------------------------------------------------------- encode / decode
/// Encoders write DLC 8, the counter (taken modulo 15) and the CRC. Values are
/// scaled and saturated to the field, not range-checked: a peer injecting
/// out-of-range values must be able to send them. NaN force -> "not available".
Frame encode_force(std::uint32_t id, std::uint8_t counter, const ForcePayload& p) noexcept;
Frame encode_override(std::uint32_t id, std::uint8_t counter, const OverridePayload& p) noexcept;
Frame encode_status(std::uint32_t id, std::uint8_t counter, const StatusPayload& p) noexcept;
Frame encode_heartbeat(std::uint32_t id, std::uint8_t counter, const HeartbeatPayload& p) noexcept;

/// Decoders check layout, CRC, counter validity, reserved bits and range, in
/// that order, and write `out`/`counter` only when they return kNone. They do
/// not check the identifier (the caller dispatches on it) nor the counter
/// sequence (see CounterCheck).
DecodeError decode_force(const Frame& f, ForcePayload& out, std::uint8_t& counter) noexcept;
DecodeError decode_override(const Frame& f, OverridePayload& out, std::uint8_t& counter) noexcept;
DecodeError decode_status(const Frame& f, StatusPayload& out, std::uint8_t& counter) noexcept;
DecodeError decode_heartbeat(const Frame& f, HeartbeatPayload& out, std::uint8_t& counter) noexcept;

/// Re-computes the CRC after a caller changed payload bytes (tests, fault injection).
void reseal(Frame& f, std::uint16_t data_id) noexcept;

// ------------------------------------------------------------ rolling counter
/// E2E P1 sequence check of the counter of one stream.
enum class CounterVerdict : std::uint8_t {
  kInitial,   ///< first frame after reset(): accepted, sets the reference
  kOk,        ///< delta 1
  kOkLost,    ///< delta 2..max_delta: accepted, delta-1 frames were lost
  kRepeated,  ///< delta 0: frozen counter or duplicate, reject
  kJumped,    ///< delta > max_delta: reject, resynchronise on this frame
};

class CounterCheck {
 public:
  /// `max_delta` in 1..14: the largest accepted step (1 = no loss tolerated).
  explicit CounterCheck(std::uint8_t max_delta = 2) noexcept;
  CounterVerdict check(std::uint8_t counter) noexcept;
  /// Frames lost according to the last verdict (delta - 1 for kOkLost, else 0).
  [[nodiscard]] std::uint8_t last_lost() const noexcept { return last_lost_; }
  /// Forget the reference (after a stream timeout the counter may have wrapped).
  void reset() noexcept { has_reference_ = false; }

 private:
  std::uint8_t max_delta_;
  std::uint8_t last_ = 0;
  std::uint8_t last_lost_ = 0;
  bool has_reference_ = false;
};

/// Next counter value after `c` (0..14, wraps).
constexpr std::uint8_t next_counter(std::uint8_t c) noexcept {
  return static_cast<std::uint8_t>((c + 1u) % kCounterModulo);
}

}  // namespace cncfnn::hal::can
