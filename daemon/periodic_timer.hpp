#pragma once
// Absolute-deadline periodic wake-up (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC), so that the period does not drift with the work done.

#include <cstdint>

namespace cncfnn::daemon {

struct WakeUp {
  std::int64_t deadline_ns = 0;  ///< when this cycle should have started
  std::int64_t now_ns = 0;       ///< when it did
  std::int64_t latency_ns = 0;   ///< now - deadline
  std::int64_t dt_ns = 0;        ///< since the previous wake-up
  std::uint64_t missed = 0;      ///< deadlines skipped before this one (overrun)
};

class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::int64_t period_ns) noexcept : period_ns_(period_ns) {}

  /// First deadline one period after `now_ns`.
  void start(std::int64_t now_ns) noexcept;
  /// Sleeps until the next deadline. If the work already ran past it, counts
  /// one overrun and skips to the first deadline still in the future.
  WakeUp wait() noexcept;

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;
  std::int64_t last_wake_ns_ = 0;
  std::uint64_t overruns_ = 0;
};

}  // namespace cncfnn::daemon
