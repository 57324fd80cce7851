#pragma once
// The backends' time base: CLOCK_MONOTONIC in nanoseconds, the clock the
// daemon's loop passes to read()/write() (daemon/monotonic_clock.hpp is the
// same clock; hal must not depend on daemon/).

#include <time.h>

#include <cstdint>

namespace cncfnn::hal {

[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace cncfnn::hal
