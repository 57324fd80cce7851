#pragma once
// Force source on a comedi analog input device (force_source: comedi;
// docs/hardware.md): a charge amplifier's +-10 V outputs sampled by a DAQ
// card (PCL-818HG through pcl818, NI PCI-6221 through ni_pcimio, ...).
//
// Lifecycle: configure() opens and checks the device, sizes the read buffer
// (may throw); activate() starts a streaming command (TRIG_TIMER scans,
// TRIG_NONE stop); read() drains the device fd without blocking and
// allocates nothing; deactivate() cancels the command (the device stays
// open). An overrun (EPIPE) or a lost device (ENODEV, other errors) ends the
// stream: the fault is reported every period until the next activate().

#include <cstdint>
#include <vector>

#include "hal/comedi_config.hpp"
#include "hal/comedi_device.hpp"
#include "hal/comedi_scan_decoder.hpp"
#include "hal/force_source.hpp"

namespace cncfnn::hal {

class ComediForceSource final : public ForceSource {
 public:
  /// Throws std::invalid_argument on an invalid config.
  explicit ComediForceSource(ComediConfig config);

  void configure() override;
  void activate() override;
  void deactivate() noexcept override;
  /// Status: kOk with fresh scans and no fault; kStale with none (and
  /// kSensorFaultStale once stale_timeout_us passed); kFault with any other
  /// fault bit (rail, overrun = kSensorFaultCounter, device gone =
  /// kSensorFaultBusOff); kNotActive outside activate()..deactivate().
  Status read(std::int64_t now_ns, ForceBlock& out) noexcept override;

  [[nodiscard]] LinkCounters link_counters() const noexcept override { return to_link_counters(decoder_.stats()); }
  [[nodiscard]] const std::string& description() const noexcept { return device_.description(); }

 private:
  ComediConfig config_;
  ComediDevice device_;
  ComediScanDecoder decoder_{ComediScanLayout{}};
  std::vector<std::uint8_t> buffer_;  // sized at configure(), reused by read()
  bool active_ = false;
};

}  // namespace cncfnn::hal
