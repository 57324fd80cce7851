#include "hal/comedi_scan_decoder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace cncfnn::hal {

ComediPolynomial linear_range_polynomial(double min_v, double max_v, std::uint32_t maxdata) noexcept {
  ComediPolynomial p;
  p.order = 1;
  p.origin = 0.0;
  p.c[0] = min_v;
  p.c[1] = maxdata > 0 ? (max_v - min_v) / static_cast<double>(maxdata) : 0.0;
  return p;
}

double to_volts(const ComediPolynomial& p, std::uint32_t raw) noexcept {
  const double x = static_cast<double>(raw) - p.origin;
  double v = 0.0;
  double xi = 1.0;
  const unsigned order = std::min<unsigned>(p.order, static_cast<unsigned>(p.c.size() - 1));
  for (unsigned i = 0; i <= order; ++i) {
    v += p.c[i] * xi;
    xi *= x;
  }
  return v;
}

ComediReadResult classify_read(long n, int err) noexcept {
  if (n > 0) return ComediReadResult::kData;
  if (n == 0) return ComediReadResult::kEndOfStream;
  if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) return ComediReadResult::kWouldBlock;
  if (err == EPIPE) return ComediReadResult::kOverrun;
  return ComediReadResult::kDeviceGone;
}

LinkCounters to_link_counters(const ComediStats& s) noexcept {
  LinkCounters c;
  c.frames_ok = s.scans;
  c.frames_rejected = s.rail_samples;
  c.frames_lost = s.overruns;
  c.stream_timeouts = s.stale_events;
  c.rx_failures = s.device_errors;
  c.overflows = s.dropped_scans;
  return c;
}

void ComediScanDecoder::start(std::int64_t now_ns) noexcept {
  partial_bytes_ = 0;
  scans_in_block_ = 0;
  block_flags_ = 0;
  latched_ = 0;
  last_scan_ns_ = now_ns;
  last_stamp_ns_ = now_ns;
  stale_ = false;
}

void ComediScanDecoder::begin_block(ForceBlock& out) noexcept {
  out.count = 0;
  out.fault_flags = 0;
  scans_in_block_ = 0;
  block_flags_ = 0;
}

std::uint32_t ComediScanDecoder::sample(const std::uint8_t* scan, std::size_t index) const noexcept {
  const std::uint8_t* p = scan + index * layout_.bytes_per_sample;
  if (layout_.bytes_per_sample == 4) {
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    return v;
  }
  std::uint16_t v = 0;
  std::memcpy(&v, p, 2);
  return v;
}

void ComediScanDecoder::decode_scan(const std::uint8_t* scan, ForceBlock& out) noexcept {
  double f[kComediAxes] = {0.0, 0.0, 0.0};
  for (std::size_t a = 0; a < kComediAxes; ++a) {
    const ComediAxisChannel& ax = layout_.axes[a];
    if (ax.scan_index < 0) continue;
    const std::uint32_t raw = sample(scan, static_cast<std::size_t>(ax.scan_index));
    if (raw == 0 || raw >= layout_.maxdata) {  // amplifier or A/D saturated: the value is a bound, not the force
      ++stats_.rail_samples;
      block_flags_ |= kSensorFaultRail;
    }
    f[a] = to_volts(ax.to_volts, raw) * ax.n_per_v;
    if (!std::isfinite(f[a])) block_flags_ |= kSensorFaultNotFinite;
  }
  ++stats_.scans;
  ++scans_in_block_;
  if (out.count == out.samples.size()) {  // a late period: keep the newest scans
    std::move(out.samples.begin() + 1, out.samples.end(), out.samples.begin());
    --out.count;
    ++stats_.dropped_scans;
  }
  out.samples[out.count++] = ForceSample{f[0], f[1], f[2], 0};
}

void ComediScanDecoder::add_bytes(std::span<const std::uint8_t> bytes, ForceBlock& out) noexcept {
  const std::size_t scan_bytes = layout_.channels * layout_.bytes_per_sample;
  if (scan_bytes == 0 || scan_bytes > kMaxComediScanBytes) return;
  std::size_t i = 0;
  if (partial_bytes_ > 0) {  // finish the scan the previous read split
    const std::size_t take = std::min(scan_bytes - partial_bytes_, bytes.size());
    std::memcpy(partial_.data() + partial_bytes_, bytes.data(), take);
    partial_bytes_ += take;
    i = take;
    if (partial_bytes_ < scan_bytes) return;
    decode_scan(partial_.data(), out);
    partial_bytes_ = 0;
  }
  for (; i + scan_bytes <= bytes.size(); i += scan_bytes) decode_scan(bytes.data() + i, out);
  partial_bytes_ = bytes.size() - i;
  if (partial_bytes_ > 0) std::memcpy(partial_.data(), bytes.data() + i, partial_bytes_);
}

void ComediScanDecoder::add_result(ComediReadResult r) noexcept {
  switch (r) {
    case ComediReadResult::kData:
    case ComediReadResult::kWouldBlock:
      return;
    case ComediReadResult::kOverrun:
      // Scans were lost and the driver stopped the command: like a counter jump, then silence.
      if ((latched_ & kSensorFaultCounter) == 0) ++stats_.overruns;
      latched_ |= kSensorFaultCounter;
      return;
    case ComediReadResult::kEndOfStream:
    case ComediReadResult::kDeviceGone:
      // The link to the sensor is gone (detached, unplugged, or the command ended).
      if ((latched_ & kSensorFaultBusOff) == 0) ++stats_.device_errors;
      latched_ |= kSensorFaultBusOff;
      return;
  }
}

Status ComediScanDecoder::end_block(std::int64_t now_ns, ForceBlock& out) noexcept {
  // The newest scan arrived by now; the earlier ones one scan period apart
  // before it. Stamps never go back (a block right after a late one).
  if (scans_in_block_ > 0) {
    for (std::size_t i = 0; i < out.count; ++i) {
      const auto back = static_cast<std::int64_t>(out.count - 1 - i);
      out.samples[i].t_ns = std::max(now_ns - back * layout_.scan_period_ns, last_stamp_ns_);
    }
    if (out.count > 0) last_stamp_ns_ = out.samples[out.count - 1].t_ns;
    last_scan_ns_ = now_ns;
    stale_ = false;
  } else if (now_ns - last_scan_ns_ > layout_.stale_timeout_ns) {
    if (!stale_) ++stats_.stale_events;
    stale_ = true;
  }
  std::uint32_t flags = block_flags_ | latched_;
  if (stale_) flags |= kSensorFaultStale;
  out.fault_flags = flags;
  out.t_ns = out.count > 0 ? now_ns : last_scan_ns_;
  if (flags & kSensorFaultStale) return Status::kStale;
  if (flags != 0) return Status::kFault;
  return out.count > 0 ? Status::kOk : Status::kStale;
}

}  // namespace cncfnn::hal
