#pragma once
// The one real-time thread: RT set-up, then a fixed-period loop calling one
// RtCycle until a requested stop has been brought to a safe end.

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "daemon/latency_histogram.hpp"
#include "daemon/periodic_timer.hpp"
#include "daemon/rt_setup.hpp"

namespace cncfnn::daemon {

/// What the loop tells the cycle about this period.
struct CycleContext {
  WakeUp wake;
  std::uint64_t cycle = 0;     ///< 0 for the first cycle
  std::uint64_t overruns = 0;  ///< total so far
  bool stopping = false;       ///< a stop was requested: bring the cut to a safe state
  bool hard_stop = false;      ///< the stop bound is reached: the safe state at once, no ramp
};

/// One period's work. Runs on the real-time thread: no allocation, no lock,
/// no blocking I/O, no logging, no exception.
class RtCycle {
 public:
  virtual ~RtCycle() = default;
  /// Return false (only while stopping) once the safe state is reached.
  virtual bool run_cycle(const CycleContext& ctx) noexcept = 0;
};

class RtLoop {
 public:
  RtLoop(const RtSettings& settings, std::int64_t period_ns, RtCycle& cycle);
  ~RtLoop();
  RtLoop(const RtLoop&) = delete;
  RtLoop& operator=(const RtLoop&) = delete;

  /// Starts the thread and waits until its RT set-up is done; returns what
  /// was granted. Throws RtUnavailable (after stopping the thread) if the
  /// settings require RT and it was not granted.
  RtReport start();
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Stop without the ramp: from the next cycle on, the cycle is told to reach the safe state at once.
  void request_hard_stop() noexcept {
    hard_stop_.store(true, std::memory_order_release);
    stop_.store(true, std::memory_order_release);
  }
  /// Ends the loop after the cycle in progress, safe or not (the stop bound is over).
  void abandon() noexcept { abort_.store(true, std::memory_order_release); }
  /// Waits for the loop to end (after request_stop, once the cycle says safe, or after abandon()).
  void join();

  [[nodiscard]] bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  /// Progress counter for the watchdog: advances once per completed cycle.
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }
  [[nodiscard]] const LatencyHistogram& latency() const noexcept { return *latency_; }
  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }

 private:
  void thread_main() noexcept;

  RtSettings settings_;
  std::int64_t period_ns_;
  RtCycle& cycle_;
  std::unique_ptr<LatencyHistogram> latency_;
  RtReport report_;
  std::atomic<bool> setup_done_{false};
  std::atomic<bool> abort_{false};
  std::atomic<bool> stop_{false};
  std::atomic<bool> hard_stop_{false};
  std::atomic<bool> finished_{false};
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::thread thread_;
};

}  // namespace cncfnn::daemon
