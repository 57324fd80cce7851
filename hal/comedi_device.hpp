#pragma once
// One comedi analog input subdevice through comedilib: opened and queried at
// configure() (channels, range, calibration, buffer), a streaming command
// (TRIG_NOW start, TRIG_TIMER scans, TRIG_NONE stop; on boards without a
// scan timer, such as pcl818, TRIG_FOLLOW scans of TRIG_TIMER conversions
// spaced period / channels) at start(), and
// non-blocking reads of the device fd. Only built with comedilib
// (CNCFNN_HAVE_COMEDI).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "hal/comedi_config.hpp"
#include "hal/comedi_scan_decoder.hpp"

struct comedi_cmd_struct;  // comedilib's comedi_cmd

namespace cncfnn::hal {

class ComediDevice {
 public:
  ComediDevice() = default;
  ~ComediDevice();
  ComediDevice(const ComediDevice&) = delete;
  ComediDevice& operator=(const ComediDevice&) = delete;

  /// Opens the device, checks subdevice, channels, range and the command the
  /// driver accepts; returns the scan layout. Throws std::runtime_error naming
  /// the key, the value and what the device allows.
  ComediScanLayout open(const ComediConfig& config);
  /// Starts the streaming command (discarding anything buffered). Throws.
  void start();
  /// Cancels the command; the device stays open.
  void stop() noexcept;
  /// One non-blocking read: bytes read, or -1 with `err` = errno. Real-time.
  long read_some(std::span<std::uint8_t> buffer, int& err) noexcept;

  [[nodiscard]] bool is_open() const noexcept { return dev_ != nullptr; }
  /// "driver board, subdevice S, range [min, max] V, calibration: ...", for the log.
  [[nodiscard]] const std::string& description() const noexcept { return description_; }

 private:
  void close() noexcept;
  /// The streaming command of this configuration (comedi_cmd; the struct is comedilib's).
  ::comedi_cmd_struct command();

  void* dev_ = nullptr;  // comedi_t*, kept opaque so that comedilib.h stays in the .cpp
  int fd_ = -1;
  unsigned subdevice_ = 0;
  std::array<unsigned, kComediAxes> chanlist_{};
  unsigned chanlist_len_ = 0;
  unsigned scan_begin_src_ = 0;  // TRIG_TIMER, or TRIG_FOLLOW on boards without a scan timer
  unsigned scan_period_ns_ = 0;  // scan_begin_arg
  unsigned convert_src_ = 0;
  unsigned convert_ns_ = 0;      // convert_arg
  std::string description_;
};

}  // namespace cncfnn::hal
