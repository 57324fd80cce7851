#pragma once
// Counts heap allocations made by this process while a counter is armed.
// Link allocation_counter.cpp into a test binary: it replaces operator new and
// interposes malloc/calloc/realloc (Eigen allocates with malloc, not new).

#include <cstdint>

namespace cncfnn::test {

void arm_allocation_counter() noexcept;
/// Stops counting and returns the number of allocations since arming.
std::uint64_t disarm_allocation_counter() noexcept;

}  // namespace cncfnn::test
