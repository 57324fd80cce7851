#include "hal/comedi_force_source.hpp"

#include <utility>

#include "hal/monotonic_clock.hpp"

namespace cncfnn::hal {
namespace {

// Reads per period: a late period drains the backlog in a few big reads; the
// bound keeps a device that never says EAGAIN from holding the loop.
constexpr int kMaxReadsPerPeriod = 8;
// Scans one read can take: four blocks' worth, so a normal period is one read.
constexpr std::size_t kScansPerRead = 4 * kMaxForceSamplesPerBlock;

}  // namespace

ComediForceSource::ComediForceSource(ComediConfig config)
    : config_((validate_or_throw(config), std::move(config))) {}

void ComediForceSource::configure() {
  const ComediScanLayout layout = device_.open(config_);
  decoder_ = ComediScanDecoder(layout);
  buffer_.assign(kScansPerRead * layout.channels * layout.bytes_per_sample, 0);
}

void ComediForceSource::activate() {
  if (!device_.is_open()) configure();
  device_.start();
  decoder_.start(monotonic_ns());
  active_ = true;
}

void ComediForceSource::deactivate() noexcept {
  active_ = false;
  device_.stop();
}

Status ComediForceSource::read(std::int64_t now_ns, ForceBlock& out) noexcept {
  if (!active_) {
    out.count = 0;
    return Status::kNotActive;
  }
  decoder_.begin_block(out);
  for (int i = 0; i < kMaxReadsPerPeriod && !decoder_.stream_ended(); ++i) {
    int err = 0;
    const long n = device_.read_some(buffer_, err);
    const ComediReadResult r = classify_read(n, err);
    if (r != ComediReadResult::kData) {
      decoder_.add_result(r);
      break;
    }
    decoder_.add_bytes(std::span<const std::uint8_t>(buffer_.data(), static_cast<std::size_t>(n)), out);
    if (static_cast<std::size_t>(n) < buffer_.size()) break;  // drained
  }
  return decoder_.end_block(now_ns, out);
}

}  // namespace cncfnn::hal
