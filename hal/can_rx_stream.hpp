#pragma once
// Receive-side state of one periodic stream: E2E counter sequence and the
// timeout. Pure, noexcept, no allocation.

#include <cstdint>

#include "hal/can_protocol.hpp"
#include "hal/hal_status.hpp"
#include "hal/socketcan_stats.hpp"

namespace cncfnn::hal {

class CanRxStream {
 public:
  CanRxStream(std::uint8_t max_counter_delta, std::int64_t timeout_ns) noexcept
      : counter_(max_counter_delta), timeout_ns_(timeout_ns) {}

  /// Starts the timeout clock: the stream must deliver within timeout of `now_ns`.
  void start(std::int64_t now_ns) noexcept {
    counter_.reset();
    last_ns_ = now_ns;
    stale_ = false;
  }

  /// Sequence check of a frame that passed the decoder. Returns the fault bit
  /// (0 = use the frame) and counts into `stats`.
  std::uint32_t accept(std::uint8_t counter, SocketCanStats& stats) noexcept {
    switch (counter_.check(counter)) {
      case can::CounterVerdict::kRepeated: ++stats.counter_repeated; return kSensorFaultCounter;
      case can::CounterVerdict::kJumped: ++stats.counter_jumped; return kSensorFaultCounter;
      case can::CounterVerdict::kOkLost: stats.frames_lost += counter_.last_lost(); break;
      case can::CounterVerdict::kInitial:
      case can::CounterVerdict::kOk: break;
    }
    return 0;
  }

  /// The frame was used: the stream is fresh at `now_ns`.
  void mark_fresh(std::int64_t now_ns) noexcept {
    last_ns_ = now_ns;
    stale_ = false;
  }

  /// kSensorFaultStale when nothing was used within the timeout. A stale
  /// stream forgets its counter (it may have wrapped during the silence).
  std::uint32_t check_timeout(std::int64_t now_ns, SocketCanStats& stats) noexcept {
    if (timeout_ns_ <= 0 || now_ns - last_ns_ <= timeout_ns_) return 0;
    if (!stale_) ++stats.stream_timeouts;
    stale_ = true;
    counter_.reset();
    return kSensorFaultStale;
  }

  [[nodiscard]] bool stale() const noexcept { return stale_; }
  [[nodiscard]] std::int64_t last_ns() const noexcept { return last_ns_; }

 private:
  can::CounterCheck counter_;
  std::int64_t timeout_ns_;
  std::int64_t last_ns_ = 0;
  bool stale_ = false;
};

}  // namespace cncfnn::hal
