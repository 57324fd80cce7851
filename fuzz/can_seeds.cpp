// Writes the seed corpus of fuzz_can_protocol: one valid frame of each type
// (several payloads and counters) in the harness's input layout, to the
// directory given. fuzz/corpus/can_protocol/ was made with it.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hal/can_protocol.hpp"

using namespace cncfnn::hal::can;

namespace {

void write(const std::string& dir, const std::string& name, const Frame& f) {
  std::vector<std::uint8_t> bytes{static_cast<std::uint8_t>(f.id & 0xFFu), static_cast<std::uint8_t>(f.id >> 8),
                                  f.dlc, static_cast<std::uint8_t>((f.extended ? 1u : 0u) | (f.remote ? 2u : 0u))};
  bytes.insert(bytes.end(), f.data.begin(), f.data.end());
  const std::string path = dir + "/" + name;
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (out == nullptr || std::fwrite(bytes.data(), 1, bytes.size(), out) != bytes.size() || std::fclose(out) != 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  write(dir, "force_0", encode_force(kDefaultForceId, 0, ForcePayload{120.5, -80.25, 900.0, false, false}));
  write(dir, "force_1", encode_force(kDefaultForceId, 14, ForcePayload{-3000.0, 3000.0, 0.0, true, true}));
  write(dir, "override_0", encode_override(kDefaultOverrideId, 3, OverridePayload{100, false, true}));
  write(dir, "override_1", encode_override(kDefaultOverrideId, 9, OverridePayload{254, true, false}));
  write(dir, "status_0", encode_status(kDefaultStatusId, 5, StatusPayload{80, 1200, 1500, false, true, true}));
  write(dir, "status_1", encode_status(kDefaultStatusId, 11, StatusPayload{0, 0, 60000, true, false, false}));
  write(dir, "heartbeat_0", encode_heartbeat(kDefaultHeartbeatBaseId + kNodeDaemon, 1,
                                             HeartbeatPayload{NodeState::kOperational, kNodeDaemon, 123456}));
  write(dir, "heartbeat_1", encode_heartbeat(kDefaultHeartbeatBaseId + kNodeGateway, 7,
                                             HeartbeatPayload{NodeState::kFault, kNodeGateway, 0xFFFFFFFFu}));
  return 0;
}
