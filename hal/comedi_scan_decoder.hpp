#pragma once
// What the comedi force source does with the bytes and errors its reads
// return, without comedilib or a device: raw A/D codes -> volts (comedi's
// calibration polynomial, or the linear range) -> newtons per axis; sample
// stamps from the scan period; overrun, device gone and stale mapped to the
// SensorFault bits. Real-time: no allocation, no system call.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/comedi_config.hpp"
#include "hal/force_source.hpp"
#include "hal/hal_status.hpp"
#include "hal/link_counters.hpp"

namespace cncfnn::hal {

/// comedi_polynomial_t's meaning: volts = sum_{i<=order} c[i] * (raw - origin)^i.
struct ComediPolynomial {
  std::array<double, 4> c{};
  double origin = 0.0;
  unsigned order = 1;
};

/// comedi_to_phys's line for a range [min_v, max_v] over codes 0..maxdata.
[[nodiscard]] ComediPolynomial linear_range_polynomial(double min_v, double max_v, std::uint32_t maxdata) noexcept;
/// comedi_to_physical without comedilib (same formula, for any code).
[[nodiscard]] double to_volts(const ComediPolynomial& p, std::uint32_t raw) noexcept;

/// One axis of the scan: where its sample sits, and its conversion.
struct ComediAxisChannel {
  int scan_index = -1;  ///< position in the scan; -1 = axis not wired (reads 0 N)
  ComediPolynomial to_volts;
  double n_per_v = 0.0;
};

/// What a scan looks like on the device fd, fixed at configure().
struct ComediScanLayout {
  std::size_t channels = 0;          ///< samples per scan
  std::size_t bytes_per_sample = 2;  ///< 2 (sampl_t) or 4 (lsampl_t, SDF_LSAMPL)
  std::uint32_t maxdata = 0xFFFF;    ///< largest code: 0 and maxdata are the rails
  std::array<ComediAxisChannel, kComediAxes> axes{};
  std::int64_t scan_period_ns = 1'000'000;  ///< the period the driver accepted
  std::int64_t stale_timeout_ns = 5'000'000;
};

/// Longest scan in bytes: three channels of 32-bit samples.
inline constexpr std::size_t kMaxComediScanBytes = kComediAxes * 4;

/// One read() of the device fd, classified.
enum class ComediReadResult : std::uint8_t {
  kData,         ///< bytes arrived
  kWouldBlock,   ///< EAGAIN: nothing new yet
  kEndOfStream,  ///< 0 bytes: the command ended (never, with stop_src TRIG_NONE, unless stopped)
  kOverrun,      ///< EPIPE: the kernel buffer overflowed, the driver stopped the command
  kDeviceGone,   ///< ENODEV or any other error: the device was detached or broke
};

/// `n` and `err` as ::read returned them (err = errno when n < 0).
[[nodiscard]] ComediReadResult classify_read(long n, int err) noexcept;

/// What the decoder counted (published as LinkCounters).
struct ComediStats {
  std::uint64_t scans = 0;            ///< whole scans decoded
  std::uint64_t rail_samples = 0;     ///< codes at 0 or maxdata
  std::uint64_t overruns = 0;         ///< EPIPE seen
  std::uint64_t device_errors = 0;    ///< ENODEV / other errors / end of stream seen
  std::uint64_t stale_events = 0;     ///< transitions into stale
  std::uint64_t dropped_scans = 0;    ///< scans beyond one block's capacity (the oldest are dropped)
};

[[nodiscard]] LinkCounters to_link_counters(const ComediStats& s) noexcept;

class ComediScanDecoder {
 public:
  explicit ComediScanDecoder(const ComediScanLayout& layout) noexcept : layout_(layout) {}

  /// Acquisition (re)started at now_ns: no scan yet, no latched fault.
  void start(std::int64_t now_ns) noexcept;
  /// A new period: empties `out`.
  void begin_block(ForceBlock& out) noexcept;
  /// Bytes from one read; a scan split across reads is completed by the next.
  void add_bytes(std::span<const std::uint8_t> bytes, ForceBlock& out) noexcept;
  /// A read that brought no bytes. Overrun and device gone latch until start().
  void add_result(ComediReadResult r) noexcept;
  /// Stamps the block's samples, sets its flags; returns the period's status.
  Status end_block(std::int64_t now_ns, ForceBlock& out) noexcept;

  /// Overrun or device gone: reading on is pointless until start().
  [[nodiscard]] bool stream_ended() const noexcept { return latched_ != 0; }
  [[nodiscard]] const ComediStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const ComediScanLayout& layout() const noexcept { return layout_; }

 private:
  void decode_scan(const std::uint8_t* scan, ForceBlock& out) noexcept;
  [[nodiscard]] std::uint32_t sample(const std::uint8_t* scan, std::size_t index) const noexcept;

  ComediScanLayout layout_;
  ComediStats stats_;
  std::array<std::uint8_t, kMaxComediScanBytes> partial_{};  // bytes of a scan split across reads
  std::size_t partial_bytes_ = 0;
  std::size_t scans_in_block_ = 0;  // decoded this period, kept or not
  std::uint32_t block_flags_ = 0;
  std::uint32_t latched_ = 0;        // kSensorFaultCounter (overrun) / kSensorFaultBusOff (gone)
  std::int64_t last_scan_ns_ = 0;    // when the newest scan arrived (or start)
  std::int64_t last_stamp_ns_ = 0;   // newest stamp handed out: stamps never go back
  bool stale_ = false;
};

}  // namespace cncfnn::hal
