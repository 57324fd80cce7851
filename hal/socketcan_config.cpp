#include "hal/socketcan_config.hpp"

#include <cstdio>
#include <set>
#include <stdexcept>

namespace cncfnn::hal {
namespace {

constexpr std::uint32_t kMaxStandardId = 0x7FF;
constexpr std::size_t kMaxInterfaceName = 15;  // IFNAMSIZ - 1

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%X", v);
  return buf;
}

class Problems {
 public:
  explicit Problems(const std::string& prefix) : prefix_(prefix) {}
  void add(const std::string& key, const std::string& value, const std::string& rule) {
    list_.push_back(prefix_ + "." + key + " = " + value + ": " + rule);
  }
  void range(const std::string& key, std::int64_t v, std::int64_t lo, std::int64_t hi, const char* unit) {
    if (v < lo || v > hi) {
      add(key, std::to_string(v),
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit);
    }
  }
  std::vector<std::string> take() { return std::move(list_); }

 private:
  std::string prefix_;
  std::vector<std::string> list_;
};

}  // namespace

std::vector<std::string> validate(const SocketCanConfig& c, const std::string& prefix) {
  Problems p(prefix);
  if (c.interface.empty() || c.interface.size() > kMaxInterfaceName) {
    p.add("interface", "'" + c.interface + "'", "must be 1..15 characters (a network interface name)");
  } else if (c.interface.find_first_of("/ \t\n:") != std::string::npos) {
    p.add("interface", "'" + c.interface + "'", "must not contain '/', ':' or white space");
  }
  const struct {
    const char* key;
    std::uint32_t id;
  } ids[] = {{"force_id", c.force_id}, {"override_id", c.override_id}, {"status_id", c.status_id}};
  for (const auto& i : ids) {
    if (i.id > kMaxStandardId) p.add(i.key, hex(i.id), "must be a standard 11-bit ID in [0x0, 0x7FF]");
  }
  const struct {
    const char* key;
    std::uint32_t node;
  } nodes[] = {{"daemon_node", c.daemon_node},
               {"dynamometer_node", c.dynamometer_node},
               {"gateway_node", c.gateway_node}};
  for (const auto& n : nodes) {
    if (n.node < 1 || n.node > 0x7F) {
      p.add(n.key, hex(n.node), "must be in [0x1, 0x7F]");
    } else if (c.heartbeat_base_id + n.node > kMaxStandardId) {
      p.add(n.key, hex(n.node),
            "heartbeat_base_id + node = " + hex(c.heartbeat_base_id + n.node) + " exceeds 0x7FF");
    }
  }
  if (c.heartbeat_base_id > kMaxStandardId) {
    p.add("heartbeat_base_id", hex(c.heartbeat_base_id), "must be in [0x0, 0x7FF]");
  }
  // Every identifier on the bus must be distinct, or one stream would swallow another.
  std::set<std::uint32_t> seen;
  const struct {
    const char* key;
    std::uint32_t id;
  } all[] = {{"force_id", c.force_id},
             {"override_id", c.override_id},
             {"status_id", c.status_id},
             {"daemon_node", c.heartbeat_id(c.daemon_node)},
             {"dynamometer_node", c.heartbeat_id(c.dynamometer_node)},
             {"gateway_node", c.heartbeat_id(c.gateway_node)}};
  for (const auto& a : all) {
    if (!seen.insert(a.id).second) p.add(a.key, hex(a.id), "CAN ID used twice: every stream needs its own ID");
  }
  p.range("force_timeout_us", c.force_timeout_us, 500, 1000000, "us");
  p.range("status_timeout_us", c.status_timeout_us, 1000, 1000000, "us");
  if (c.heartbeat_timeout_us != 0) p.range("heartbeat_timeout_us", c.heartbeat_timeout_us, 10000, 10000000, "us (or 0 = off)");
  p.range("heartbeat_period_us", c.heartbeat_period_us, 10000, 1000000, "us");
  p.range("max_counter_delta", c.max_counter_delta, 1, 14, "(E2E counter steps)");
  p.range("max_frames_per_read", c.max_frames_per_read, 8, 4096, "frames");
  return p.take();
}

void validate_or_throw(const SocketCanConfig& c, const std::string& prefix) {
  const auto problems = validate(c, prefix);
  if (problems.empty()) return;
  std::string msg = "invalid SocketCAN configuration:";
  for (const auto& s : problems) msg += "\n  " + s;
  throw std::invalid_argument(msg);
}

}  // namespace cncfnn::hal
