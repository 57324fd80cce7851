#include "hal/comedi_device.hpp"

#include <comedilib.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace cncfnn::hal {
namespace {

comedi_t* as_comedi(void* p) { return static_cast<comedi_t*>(p); }

std::string comedi_error() { return comedi_strerror(comedi_errno()); }

constexpr const char* kAxisNames[kComediAxes] = {"x", "y", "z"};

unsigned aref_of(ComediAnalogRef r) {
  switch (r) {
    case ComediAnalogRef::kGround: return AREF_GROUND;
    case ComediAnalogRef::kCommon: return AREF_COMMON;
    case ComediAnalogRef::kDiff: return AREF_DIFF;
  }
  return AREF_GROUND;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// comedilib's calibrated converter where the device has one, else the range's line.
ComediPolynomial converter(comedi_t* dev, unsigned subdev, unsigned chan, unsigned range, bool use_calibration,
                           const comedi_calibration_t* softcal, std::string& kind) {
  comedi_polynomial_t p{};
  const bool soft = (comedi_get_subdevice_flags(dev, subdev) & SDF_SOFT_CALIBRATED) != 0;
  if (use_calibration && soft && softcal != nullptr &&
      comedi_get_softcal_converter(subdev, chan, range, COMEDI_TO_PHYSICAL, softcal, &p) == 0) {
    kind = "software calibration";
  } else if (use_calibration && !soft &&
             comedi_get_hardcal_converter(dev, subdev, chan, range, COMEDI_TO_PHYSICAL, &p) == 0) {
    kind = "comedilib converter (the range, with hardware calibration where the board has it)";
  } else {
    comedi_range* r = comedi_get_range(dev, subdev, chan, range);
    if (r == nullptr) throw std::runtime_error("comedi_get_range failed: " + comedi_error());
    kind = soft && use_calibration ? "linear range (no calibration file: run comedi_soft_calibrate)" : "linear range";
    return linear_range_polynomial(r->min, r->max, comedi_get_maxdata(dev, subdev, chan));
  }
  ComediPolynomial out;
  out.order = p.order;
  out.origin = p.expansion_origin;
  for (unsigned i = 0; i < out.c.size() && i <= p.order; ++i) out.c[i] = p.coefficients[i];
  return out;
}

// comedi_command_test until it passes as is: its steps 3 and 4 adjust the
// arguments to what the board can (e.g. the fastest conversion for
// convert_arg 0) and say so. 0 = accepted; else the step that refused.
int test_command(comedi_t* dev, comedi_cmd& cmd) {
  int test = 0;
  for (int i = 0; i < 5; ++i) {
    test = comedi_command_test(dev, &cmd);
    if (test != 3 && test != 4) break;
  }
  return test;
}

}  // namespace

ComediDevice::~ComediDevice() { close(); }

void ComediDevice::close() noexcept {
  if (dev_ != nullptr) {
    comedi_cancel(as_comedi(dev_), subdevice_);
    comedi_close(as_comedi(dev_));
  }
  dev_ = nullptr;
  fd_ = -1;
}

ComediScanLayout ComediDevice::open(const ComediConfig& c) {
  close();
  validate_or_throw(c);
  const std::string where = "hal.comedi.device = '" + c.device + "': ";
  comedi_t* dev = comedi_open(c.device.c_str());
  if (dev == nullptr) {
    throw std::runtime_error(where + "cannot open: " + comedi_error() +
                             " (is the driver loaded and the device attached? comedi_config, docs/hardware.md)");
  }
  dev_ = dev;
  auto fail = [&](const std::string& message) {
    close();
    throw std::runtime_error(message);
  };

  if (c.subdevice == kComediAutoSubdevice) {
    const int s = comedi_find_subdevice_by_type(dev, COMEDI_SUBD_AI, 0);
    if (s < 0) fail(where + "has no analog input subdevice");
    subdevice_ = static_cast<unsigned>(s);
  } else {
    subdevice_ = static_cast<unsigned>(c.subdevice);
    const int n = comedi_get_n_subdevices(dev);
    if (c.subdevice >= n) {
      fail("hal.comedi.subdevice = " + std::to_string(c.subdevice) + ": the device has " + std::to_string(n) +
           " subdevices [0, " + std::to_string(n - 1) + "]");
    }
    if (comedi_get_subdevice_type(dev, subdevice_) != COMEDI_SUBD_AI) {
      fail("hal.comedi.subdevice = " + std::to_string(c.subdevice) + ": not an analog input subdevice (-1 picks the first)");
    }
  }
  const std::string sub = "subdevice " + std::to_string(subdevice_);
  const int flags = comedi_get_subdevice_flags(dev, subdevice_);
  if ((flags & SDF_CMD_READ) == 0) fail(where + sub + " does not support streaming commands (SDF_CMD_READ)");

  const int n_channels = comedi_get_n_channels(dev, subdevice_);
  ComediScanLayout layout;
  layout.bytes_per_sample = (flags & SDF_LSAMPL) != 0 ? sizeof(lsampl_t) : sizeof(sampl_t);
  const unsigned aref = aref_of(c.aref);
  comedi_calibration_t* softcal = nullptr;
  if (c.calibration && (flags & SDF_SOFT_CALIBRATED) != 0) {
    if (char* path = comedi_get_default_calibration_path(dev)) {
      softcal = comedi_parse_calibration_file(path);
      std::free(path);
    }
  }
  std::string kind;
  chanlist_len_ = 0;
  for (std::size_t a = 0; a < kComediAxes; ++a) {
    const int ch = c.channel[a];
    if (ch == kComediNoChannel) continue;
    const std::string key = std::string("hal.comedi.channel_") + kAxisNames[a] + " = " + std::to_string(ch) + ": ";
    if (ch >= n_channels) {
      if (softcal) comedi_cleanup_calibration(softcal);
      fail(key + sub + " has " + std::to_string(n_channels) + " channels [0, " + std::to_string(n_channels - 1) + "]");
    }
    const unsigned chan = static_cast<unsigned>(ch);
    const int n_ranges = comedi_get_n_ranges(dev, subdevice_, chan);
    if (c.range >= n_ranges) {
      if (softcal) comedi_cleanup_calibration(softcal);
      fail("hal.comedi.range = " + std::to_string(c.range) + ": channel " + std::to_string(ch) + " has " +
           std::to_string(n_ranges) + " ranges [0, " + std::to_string(n_ranges - 1) + "] (comedi_board_info lists them)");
    }
    const unsigned range = static_cast<unsigned>(c.range);
    ComediAxisChannel& ax = layout.axes[a];
    ax.scan_index = static_cast<int>(chanlist_len_);
    ax.n_per_v = c.n_per_v[a];
    try {
      ax.to_volts = converter(dev, subdevice_, chan, range, c.calibration, softcal, kind);
    } catch (const std::runtime_error& e) {
      if (softcal) comedi_cleanup_calibration(softcal);
      fail(key + e.what());
    }
    layout.maxdata = comedi_get_maxdata(dev, subdevice_, chan);
    chanlist_[chanlist_len_++] = CR_PACK(chan, range, aref);
  }
  if (softcal) comedi_cleanup_calibration(softcal);
  layout.channels = chanlist_len_;

  if (c.buffer_kib != 0 && comedi_set_buffer_size(dev, subdevice_, c.buffer_kib * 1024u) < 0) {
    fail("hal.comedi.buffer_kib = " + std::to_string(c.buffer_kib) + ": " + comedi_error() +
         " (above the device's maximum buffer size? comedi_config --read-buffer)");
  }

  // The command the driver accepts: comedi_command_test may adjust the period.
  comedi_cmd mask{};
  if (comedi_get_cmd_src_mask(dev, subdevice_, &mask) < 0 || (mask.stop_src & TRIG_NONE) == 0) {
    fail(where + sub + " cannot stream without end (stop TRIG_NONE)");
  }
  const auto period_ns = static_cast<unsigned>(std::lround(1e9 / c.scan_rate_hz));
  if ((mask.scan_begin_src & TRIG_TIMER) != 0) {
    // A scan every period; within it convert as fast as the board can (TRIG_TIMER at its minimum), or at once.
    scan_begin_src_ = TRIG_TIMER;
    convert_src_ = (mask.convert_src & TRIG_TIMER) != 0 ? TRIG_TIMER : TRIG_NOW;
    scan_period_ns_ = period_ns;
    convert_ns_ = 0;
  } else if ((mask.scan_begin_src & TRIG_FOLLOW) != 0 && (mask.convert_src & TRIG_TIMER) != 0) {
    // Boards without a scan timer (pcl818): conversions evenly spaced, scans back to back.
    scan_begin_src_ = TRIG_FOLLOW;
    convert_src_ = TRIG_TIMER;
    scan_period_ns_ = 0;
    convert_ns_ = period_ns / chanlist_len_;
  } else {
    fail(where + sub + " cannot stream timed scans (neither scan_begin TRIG_TIMER nor TRIG_FOLLOW with convert TRIG_TIMER)");
  }
  comedi_cmd cmd = command();
  const int test = test_command(dev, cmd);
  if (test != 0 || cmd.scan_begin_src != scan_begin_src_ || cmd.stop_src != TRIG_NONE) {
    if (test == 5) {
      fail("hal.comedi.channel_x/y/z: " + sub +
           " refuses this channel list (comedi_command_test step 5; pcl818 takes only consecutive channels, "
           "e.g. 0, 1, 2)");
    }
    fail("hal.comedi.scan_rate_hz = " + fmt(c.scan_rate_hz) + ": " + sub +
         " does not accept a timed streaming command for these channels (comedi_command_test returned " +
         std::to_string(test) + ")");
  }
  // What the driver made of the period (rounded to its clock); start() sends exactly this.
  scan_period_ns_ = cmd.scan_begin_arg;
  convert_ns_ = cmd.convert_arg;
  layout.scan_period_ns = scan_begin_src_ == TRIG_TIMER ? static_cast<std::int64_t>(cmd.scan_begin_arg)
                                                        : static_cast<std::int64_t>(cmd.convert_arg) * chanlist_len_;
  layout.stale_timeout_ns = c.stale_timeout_us * 1000;

  fd_ = comedi_fileno(dev);
  if (comedi_get_read_subdevice(dev) != static_cast<int>(subdevice_) && comedi_set_read_subdevice(dev, subdevice_) < 0) {
    fail(where + "cannot make " + sub + " the read subdevice: " + comedi_error());
  }
  if (fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK) < 0) {
    fail(where + "cannot make the fd non-blocking: " + std::strerror(errno));
  }
  comedi_range* r = comedi_get_range(dev, subdevice_, chanlist_[0] & 0xFFFF, static_cast<unsigned>(c.range));
  description_ = std::string(comedi_get_driver_name(dev)) + " " + comedi_get_board_name(dev) + ", " + sub +
                 ", range " + std::to_string(c.range) +
                 (r ? " [" + fmt(r->min) + ", " + fmt(r->max) + "] V" : std::string()) + ", " +
                 std::to_string(chanlist_len_) + " channels, scan period " + std::to_string(layout.scan_period_ns) +
                 " ns (" + (scan_begin_src_ == TRIG_TIMER ? "scan timer" : "conversion timer, scans back to back") +
                 "), " + kind;
  return layout;
}

comedi_cmd ComediDevice::command() {
  comedi_cmd cmd{};
  cmd.subdev = subdevice_;
  cmd.flags = 0;
  cmd.start_src = TRIG_NOW;
  cmd.start_arg = 0;
  cmd.scan_begin_src = scan_begin_src_;
  cmd.scan_begin_arg = scan_period_ns_;  // TRIG_FOLLOW: 0
  cmd.convert_src = convert_src_;
  cmd.convert_arg = convert_ns_;  // first 0 with a scan timer: comedi_command_test raises it to the board's fastest
  cmd.scan_end_src = TRIG_COUNT;
  cmd.scan_end_arg = chanlist_len_;
  cmd.stop_src = TRIG_NONE;
  cmd.stop_arg = 0;
  cmd.chanlist = chanlist_.data();
  cmd.chanlist_len = chanlist_len_;
  return cmd;
}

void ComediDevice::start() {
  if (dev_ == nullptr) throw std::runtime_error("comedi force source: start() before open()");
  comedi_t* dev = as_comedi(dev_);
  comedi_cancel(dev, subdevice_);  // a command of a previous activation, and its buffered scans
  comedi_cmd cmd = command();
  if (test_command(dev, cmd) != 0 || comedi_command(dev, &cmd) < 0) {
    throw std::runtime_error("comedi force source: comedi_command on subdevice " + std::to_string(subdevice_) +
                             " failed: " + comedi_error());
  }
}

void ComediDevice::stop() noexcept {
  if (dev_ != nullptr) comedi_cancel(as_comedi(dev_), subdevice_);
}

long ComediDevice::read_some(std::span<std::uint8_t> buffer, int& err) noexcept {
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  err = n < 0 ? errno : 0;
  return static_cast<long>(n);
}

}  // namespace cncfnn::hal
