#pragma once
// Wake-up latency histogram in 1 us bins, written by the real-time thread
// (relaxed atomic increments: no lock, no allocation) and read by anyone.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace cncfnn::daemon {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBins = 20'000;  ///< 0..19 999 us; above goes to overflow

  void record(std::int64_t latency_ns) noexcept;
  void clear() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept;
  [[nodiscard]] std::uint64_t overflow() const noexcept { return overflow_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return max_ns_.load(std::memory_order_relaxed); }
  /// Smallest bin value v (us) such that at least fraction q of the samples
  /// are <= v + 1 us; max_ns()/1000 if q falls into the overflow; -1 if empty.
  [[nodiscard]] double percentile_us(double q) const noexcept;
  [[nodiscard]] std::uint64_t bin(std::size_t us) const noexcept {
    return us < kBins ? bins_[us].load(std::memory_order_relaxed) : overflow();
  }

 private:
  std::array<std::atomic<std::uint32_t>, kBins> bins_{};
  std::atomic<std::uint64_t> overflow_{0};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace cncfnn::daemon
