#include "daemon/rt_setup.hpp"

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace cncfnn::daemon {

namespace {

void add_problem(RtReport& r, const std::string& what) {
  if (!r.problems.empty()) r.problems += "; ";
  r.problems += what;
}

}  // namespace

bool set_thread_name(const char* name) noexcept { return pthread_setname_np(pthread_self(), name) == 0; }

int make_thread_normal() noexcept {
  sched_param sp{};
  sp.sched_priority = 0;
  return pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
}

void apply_process_rt(const RtSettings& s, RtReport& report) {
  if (!s.enabled) return;
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  if (s.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      report.memory_locked = true;
    } else {
      add_problem(report, std::string("mlockall failed: ") + std::strerror(errno) +
                              " (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)");
    }
  }
}

void apply_thread_rt(const RtSettings& s, RtReport& report) noexcept {
  if (!s.enabled) return;
  prctl(PR_SET_TIMERSLACK, 1UL);  // wake-ups exactly at the deadline, not up to 50 us late
  // Messages are built here only on failure, before the loop starts.
  try {
    sched_param sp{};
    sp.sched_priority = s.priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      report.fifo = true;
    } else {
      add_problem(report, "SCHED_FIFO priority " + std::to_string(s.priority) +
                              " refused: " + std::strerror(rc) +
                              " (needs CAP_SYS_NICE or LimitRTPRIO; under systemd with "
                              "CONFIG_RT_GROUP_SCHED also an RT budget for the cgroup)");
    }
    if (s.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(static_cast<unsigned>(s.cpu), &set);
      const int arc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      if (arc == 0) {
        report.pinned = true;
      } else {
        add_problem(report, "pinning to CPU " + std::to_string(s.cpu) + " refused: " + std::strerror(arc));
      }
    }
  } catch (...) {
    report.problems = "real-time set-up failed (out of memory while reporting)";
  }
  prefault_stack(s.prefault_stack_bytes);
}

void prefault_stack(std::size_t bytes) noexcept {
  // Touch one byte per page of a stack block of the requested size, so the
  // pages are mapped (and, after mlockall, locked) before the loop runs.
  constexpr std::size_t kPage = 4096;
  if (bytes == 0) return;
  auto* block = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kPage) block[i] = 0;
}

}  // namespace cncfnn::daemon
