#include "daemon/sd_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace cncfnn::daemon {

SdNotifier::SdNotifier() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  enabled_ = sock != nullptr && *sock != '\0';
  std::uint64_t usec = 0;
  if (enabled_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

void SdNotifier::ready(const std::string& status) {
  if (!enabled_) return;
  const std::string msg = "READY=1\nSTATUS=" + status;
  sd_notify(0, msg.c_str());
}

void SdNotifier::status(const std::string& status) {
  if (!enabled_) return;
  const std::string msg = "STATUS=" + status;
  sd_notify(0, msg.c_str());
}

void SdNotifier::stopping() {
  if (enabled_) sd_notify(0, "STOPPING=1");
}

bool SdNotifier::watchdog(std::uint64_t loop_cycles, std::int64_t now_ns) {
  if (!enabled_ || watchdog_usec_ == 0) return false;
  const auto interval_ns = static_cast<std::int64_t>(watchdog_usec_) * 1000 / 2;
  if (have_cycles_ && now_ns - last_ping_ns_ < interval_ns) return false;
  // A stalled loop gets no ping: systemd then kills and restarts us.
  if (have_cycles_ && loop_cycles == last_cycles_) return false;
  have_cycles_ = true;
  last_cycles_ = loop_cycles;
  last_ping_ns_ = now_ns;
  sd_notify(0, "WATCHDOG=1");
  return true;
}

}  // namespace cncfnn::daemon
