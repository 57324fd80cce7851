#pragma once
// Real-time set-up of the process and of the loop thread: memory locking,
// SCHED_FIFO, CPU affinity, prefaulted stack. Start-up only (may allocate).

#include <cstddef>
#include <stdexcept>
#include <string>

namespace cncfnn::daemon {

struct RtSettings {
  bool enabled = true;       ///< try SCHED_FIFO, mlockall and affinity at all
  bool required = false;     ///< refuse to run when any of them is not permitted
  int priority = 80;         ///< SCHED_FIFO priority, 1..99
  int cpu = -1;              ///< CPU to pin the loop thread to; -1 = no pinning
  bool lock_memory = true;   ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes = 256 * 1024;
};

/// What was actually granted; `problems` names each refusal and its fix.
struct RtReport {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  std::string problems;
  /// The thread's part (FIFO, pinning) was granted; memory locking is the process's.
  [[nodiscard]] bool thread_complete(const RtSettings& s) const noexcept {
    return !s.enabled || (fifo && (pinned || s.cpu < 0));
  }
};

class RtUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thread names (15 characters at most): the loop, and the threads that must never compete with it.
inline constexpr const char* kRtThreadName = "cncfnnd-rt";
inline constexpr const char* kLogThreadName = "cncfnnd-log";

/// Names the calling thread (pthread_setname_np); false if refused.
bool set_thread_name(const char* name) noexcept;
/// Puts the calling thread under SCHED_OTHER (priority 0) whatever it
/// inherited: started under `chrt -f`, or a unit with CPUSchedulingPolicy,
/// the service and logging threads would otherwise compete with the loop.
/// Lowering needs no privilege; returns the errno-style code (0 = done).
int make_thread_normal() noexcept;

/// Process-wide part, before any thread starts: mlockall and malloc tuning
/// (no trimming, no mmap'ed chunks, so that freed memory stays locked).
void apply_process_rt(const RtSettings& s, RtReport& report);
/// Calling thread's part: SCHED_FIFO at s.priority, affinity, stack prefault.
void apply_thread_rt(const RtSettings& s, RtReport& report) noexcept;
/// Touches `bytes` of stack so later page faults cannot happen in the loop.
void prefault_stack(std::size_t bytes) noexcept;

}  // namespace cncfnn::daemon
