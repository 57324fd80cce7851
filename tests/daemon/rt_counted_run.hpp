#pragma once
// Runs an RtCycle on the real RtLoop for N cycles with allocation and lock
// counting switched on inside the RT thread (first cycle excluded: it turns
// counting on).

#include <sys/prctl.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "daemon/rt_loop.hpp"
#include "tests/daemon/alloc_lock_counter.hpp"

namespace cncfnn::test {

struct CountedRun {
  std::uint64_t cycles = 0;
  std::uint64_t allocations = 0;
  std::uint64_t locks = 0;
};

class CountingWrapper : public daemon::RtCycle {
 public:
  CountingWrapper(daemon::RtCycle& inner, std::uint64_t n) : inner_(inner), n_(n) {}
  bool run_cycle(const daemon::CycleContext& ctx) noexcept override {
    if (ctx.cycle == 0) {
      prctl(PR_SET_TIMERSLACK, 1UL);  // no 50 us default slack on each sleep
      set_counting_on_this_thread(true);
    }
    if (counted_ < n_) {
      daemon::CycleContext c = ctx;
      c.stopping = false;
      (void)inner_.run_cycle(c);
      ++counted_;
      if (counted_ == n_) {
        set_counting_on_this_thread(false);
        done_.store(true);
      }
    }
    return false;  // when stopping: safe at once
  }
  [[nodiscard]] bool done() const { return done_.load(); }
  [[nodiscard]] std::uint64_t counted() const { return counted_; }

 private:
  daemon::RtCycle& inner_;
  std::uint64_t n_;
  std::uint64_t counted_ = 0;
  std::atomic<bool> done_{false};
};

/// 10 us period: 10^5 cycles in about a second (overruns do not matter here).
inline CountedRun run_counted(daemon::RtCycle& cycle, std::uint64_t n) {
  reset_counts();
  CountingWrapper wrapper(cycle, n);
  daemon::RtSettings s;
  s.enabled = false;
  daemon::RtLoop loop(s, 10'000, wrapper);
  (void)loop.start();
  while (!wrapper.done()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  loop.request_stop();
  loop.join();
  return CountedRun{wrapper.counted(), counted_allocations(), counted_locks()};
}

}  // namespace cncfnn::test
