// CAN frame decoders. Input: id (2 bytes, little endian), dlc, flags
// (bit 0 extended, bit 1 remote, bit 2 reseal: recompute the E2E CRC for the
// decoder tried so that the payload checks are reached), then up to 8 data
// bytes. Every frame goes through the four decoders; one that is accepted must
// be the frame its encoder writes for the decoded payload, byte for byte.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "hal/can_protocol.hpp"

using namespace cncfnn::hal::can;

namespace {

bool same(const Frame& a, const Frame& b) {
  return a.id == b.id && a.dlc == b.dlc && a.extended == b.extended && a.remote == b.remote && a.data == b.data;
}

template <class Payload, class Decode, class Encode>
void check(Frame f, bool reseal_first, std::uint16_t data_id, Decode decode, Encode encode) {
  if (reseal_first) reseal(f, data_id);
  Payload p;
  std::uint8_t counter = 0xFF;
  const DecodeError e = decode(f, p, counter);
  if (to_string(e) == nullptr) std::abort();
  if (e != DecodeError::kNone) return;
  if (counter >= kCounterModulo) std::abort();
  if (!same(encode(f.id, counter, p), f)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  Frame f;
  f.id = static_cast<std::uint32_t>(data[0]) | (static_cast<std::uint32_t>(data[1]) << 8);
  f.dlc = data[2];
  f.extended = (data[3] & 1u) != 0;
  f.remote = (data[3] & 2u) != 0;
  const bool reseal_first = (data[3] & 4u) != 0;
  std::copy_n(data + 4, std::min<std::size_t>(size - 4, f.data.size()), f.data.begin());
  check<ForcePayload>(f, reseal_first, kDataIdForce, decode_force, encode_force);
  check<OverridePayload>(f, reseal_first, kDataIdOverride, decode_override, encode_override);
  check<StatusPayload>(f, reseal_first, kDataIdStatus, decode_status, encode_status);
  check<HeartbeatPayload>(f, reseal_first, kDataIdHeartbeat, decode_heartbeat, encode_heartbeat);
  return 0;
}
