#pragma once
// systemd notification (sd_notify): READY=1, STATUS=, STOPPING=1 and a
// watchdog that pings only while the real-time loop makes progress.
// Service thread only. Without NOTIFY_SOCKET every call is a no-op.

#include <cstdint>
#include <string>

namespace cncfnn::daemon {

class SdNotifier {
 public:
  /// Reads NOTIFY_SOCKET / WATCHDOG_USEC from the environment.
  SdNotifier();

  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  /// Watchdog timeout systemd expects, 0 if no watchdog.
  [[nodiscard]] std::uint64_t watchdog_usec() const noexcept { return watchdog_usec_; }

  void ready(const std::string& status);
  void status(const std::string& status);
  void stopping();
  /// Call often. Sends WATCHDOG=1 at half the watchdog interval, but only if
  /// `loop_cycles` advanced since the previous ping; returns true if it pinged.
  bool watchdog(std::uint64_t loop_cycles, std::int64_t now_ns);

 private:
  bool enabled_ = false;
  std::uint64_t watchdog_usec_ = 0;
  std::uint64_t last_cycles_ = 0;
  bool have_cycles_ = false;
  std::int64_t last_ping_ns_ = 0;
};

}  // namespace cncfnn::daemon
