#include "daemon/latency_histogram.hpp"

#include <cmath>

namespace cncfnn::daemon {

void LatencyHistogram::record(std::int64_t latency_ns) noexcept {
  if (latency_ns < 0) latency_ns = 0;  // woke before the deadline: clock granularity
  const auto us = static_cast<std::size_t>(latency_ns / 1000);
  if (us < kBins) {
    bins_[us].fetch_add(1, std::memory_order_relaxed);
  } else {
    overflow_.fetch_add(1, std::memory_order_relaxed);
  }
  count_.fetch_add(1, std::memory_order_relaxed);
  if (latency_ns > max_ns_.load(std::memory_order_relaxed)) {
    max_ns_.store(latency_ns, std::memory_order_relaxed);  // single writer
  }
}

void LatencyHistogram::clear() noexcept {
  for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
  overflow_.store(0, std::memory_order_relaxed);
  count_.store(0, std::memory_order_relaxed);
  max_ns_.store(0, std::memory_order_relaxed);
}

std::uint64_t LatencyHistogram::count() const noexcept {
  return count_.load(std::memory_order_relaxed);
}

double LatencyHistogram::percentile_us(double q) const noexcept {
  std::uint64_t total = 0;
  for (const auto& b : bins_) total += b.load(std::memory_order_relaxed);
  total += overflow();
  if (total == 0) return -1.0;
  const auto need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i].load(std::memory_order_relaxed);
    if (seen >= need && seen > 0) return static_cast<double>(i);
  }
  return static_cast<double>(max_ns()) / 1000.0;
}

}  // namespace cncfnn::daemon
