#pragma once
// The loop's one time base: CLOCK_MONOTONIC in nanoseconds.

#include <time.h>

#include <cstdint>

namespace cncfnn::daemon {

inline constexpr std::int64_t kNsPerS = 1'000'000'000;

[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

[[nodiscard]] inline timespec to_timespec(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  return ts;
}

}  // namespace cncfnn::daemon
