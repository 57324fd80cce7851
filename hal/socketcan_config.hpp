#pragma once
// Settings of the SocketCAN backends (docs/can-protocol.md). The daemon fills
// this from YAML; validate() names every problem with key, value and allowed
// range, so a bad config is rejected before a socket is opened.

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can_protocol.hpp"

namespace cncfnn::hal {

struct SocketCanConfig {
  std::string interface = "vcan0";  ///< network interface, 1..15 characters
  std::uint32_t force_id = can::kDefaultForceId;
  std::uint32_t override_id = can::kDefaultOverrideId;
  std::uint32_t status_id = can::kDefaultStatusId;
  std::uint32_t heartbeat_base_id = can::kDefaultHeartbeatBaseId;  ///< heartbeat ID = base + node
  std::uint32_t daemon_node = can::kNodeDaemon;
  std::uint32_t dynamometer_node = can::kNodeDynamometer;
  std::uint32_t gateway_node = can::kNodeGateway;
  std::int64_t force_timeout_us = 5000;        ///< no accepted force frame for this long -> stale
  std::int64_t status_timeout_us = 20000;      ///< no accepted CNC status for this long -> stale
  std::int64_t heartbeat_timeout_us = 350000;  ///< node heartbeat missing -> stale; 0 = not monitored
  std::int64_t heartbeat_period_us = 100000;   ///< the daemon's own heartbeat
  std::uint32_t max_counter_delta = 3;         ///< largest accepted counter step (E2E P1 MaxDeltaCounter)
  std::uint32_t max_frames_per_read = 256;     ///< drain budget per read(): bounds a babbling node's cost

  [[nodiscard]] std::uint32_t heartbeat_id(std::uint32_t node) const { return heartbeat_base_id + node; }
};

/// Every problem of `c`, one line each: "<prefix>.<key> = <value>: <rule>".
/// Empty when the config is valid.
std::vector<std::string> validate(const SocketCanConfig& c, const std::string& prefix = "hal.can");

/// Throws std::invalid_argument listing every problem, one per line.
void validate_or_throw(const SocketCanConfig& c, const std::string& prefix = "hal.can");

}  // namespace cncfnn::hal
