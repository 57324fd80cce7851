#pragma once
// Counts heap allocations and lock acquisitions made by threads that opted
// in (Drake's LimitMalloc idea). Linking alloc_lock_counter.cpp replaces
// operator new/delete and interposes malloc, calloc, realloc, free,
// posix_memalign, aligned_alloc and the pthread lock calls.

#include <cstdint>

namespace cncfnn::test {

/// Counting applies to the calling thread only while enabled.
void set_counting_on_this_thread(bool on) noexcept;
[[nodiscard]] std::uint64_t counted_allocations() noexcept;
[[nodiscard]] std::uint64_t counted_locks() noexcept;
void reset_counts() noexcept;

}  // namespace cncfnn::test
