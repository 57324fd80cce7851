// cncfnnd on the comedi force source against the kernel's comedi_test
// device (a fake DAQ card; run-in-vm.sh --module "comedi_test amplitude=...
// period=..."), observed over LCM from this process:
//  - the waveform: comedi_test's channel 0 is a sawtooth from -A to +A, its
//    channel 1 a square wave of +-A, both of the module's period; x on
//    channel 0, y on channel 1 give a resultant in the cutting plane between
//    A*k (sawtooth at 0) and sqrt(2)*A*k (at its ends), its minimum once per
//    period: both levels and the period are checked against the options;
//  - an overrun (the daemon stopped with SIGSTOP for longer than its 4 KiB
//    acquisition buffer lasts; the kernel logs "buffer overrun" and read()
//    says EPIPE) and a device removed while streaming (rmmod -f comedi_test:
//    the hot-unplug path, comedi_config -r refuses a busy device) each reach
//    the supervisor as a sensor fault (kSensorFaultCounter, kSensorFaultBusOff),
//    which ramps to FMIN and holds the feed; the daemon still stops in the
//    safe state on SIGTERM.
// Two daemon runs in the one VM boot (either fault ends the stream until the
// next start). Prints HIL-COMEDI lines with what it measured.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/safety_supervisor.hpp"
#include "daemon/daemon_config.hpp"
#include "hal/hal_status.hpp"
#include "hal/monotonic_clock.hpp"
#include "tests/daemon/daemon_process.hpp"
#include "tests/daemon/effective_config.hpp"
#include "tests/daemon/lcm_capture.hpp"
#include "tests/support/config_text.hpp"

namespace cncfnn::test {
namespace {

namespace fs = std::filesystem;
using core::SupervisorMode;

constexpr std::int64_t kMs = 1'000'000;
constexpr double kS = 1e9;

// comedi_test's options (tests/hil/CMakeLists.txt passes them to the module).
constexpr double kAmplitudeV = CNCFNN_COMEDI_TEST_AMPLITUDE_UV / 1e6;
constexpr double kPeriodS = CNCFNN_COMEDI_TEST_PERIOD_US / 1e6;
// The daemon's scale: A * k stays below the supervisor's cut_on_force_n
// (150 N), so the waveform is an air cut and only sensor faults act.
constexpr double kNPerV = 20.0;
constexpr int kLoopPeriodUs = 4000;  // what the TCG VM holds (tests/hil/daemon_canpeer_test.cpp)
constexpr int kScanRateHz = 2000;
constexpr int kBufferKib = 4;  // 4096 B / (3 channels * 2 B) = 682 scans = 0.34 s at 2 kHz
constexpr double kStopS = 1.0;  // SIGSTOP: well past the buffer's 0.34 s
constexpr int kWavePeriods = 10;  // of the waveform observed

bool is_mode(const cncfnn_lcm::status_t& s, SupervisorMode m) { return s.mode == static_cast<int8_t>(m); }

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class DaemonOnComedi : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* mode = std::getenv("CNCFNN_HIL_RUN_MODE");
    // It removes the driver module: only in the throw-away VM, only on comedi_test.
    if (mode == nullptr || std::string(mode) != "vm") GTEST_SKIP() << "only in run-in-vm.sh's VM (it rmmods a driver)";
    if (read_all("/proc/comedi").find("comedi_test") == std::string::npos) {
      GTEST_SKIP() << "no comedi_test device in /proc/comedi (run-in-vm.sh --module comedi_test ...)";
    }
    dir_ = fs::temp_directory_path() / ("cncfnn-hil-comedi-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    url_ = "udpm://239.255.76.67:" + std::to_string(21000 + getpid() % 20000) + "?ttl=0";
    std::string c = effective_shipped_config();
    c = replace_once(c, "  period_us: 1000 ", "  period_us: " + std::to_string(kLoopPeriodUs) + " ");
    c = replace_once(c, "  cpu: 1 ", "  cpu: -1 ");
    c = replace_once(c, "  force_source: emulated ", "  force_source: comedi ");
    for (const char* axis : {"x", "y", "z"}) {
      c = replace_once(c, std::string("    n_per_v_") + axis + ": 500 ",
                       std::string("    n_per_v_") + axis + ": " + (axis[0] == 'y' ? "-" : "") +
                           std::to_string(kNPerV) + " ");
    }
    c = replace_once(c, "    scan_rate_hz: 1000 ", "    scan_rate_hz: " + std::to_string(kScanRateHz) + " ");
    c = replace_once(c, "    buffer_kib: 0 ", "    buffer_kib: " + std::to_string(kBufferKib) + " ");
    // Timeouts with room for the VM's stalls and for comedi_test, which
    // makes its scans in a timer once per jiffy (4 ms at Debian's HZ=250).
    c = replace_once(c, "    stale_timeout_us: 5000 ", "    stale_timeout_us: 50000 ");
    c = replace_once(c, "  stale_timeout_s: 0.005 ", "  stale_timeout_s: 0.05 ");
    c = replace_once(c, "\"udpm://239.255.76.67:7667?ttl=0\"", "\"" + url_ + "\"");
    config_ = dir_ / "cncfnnd.yaml";
    std::ofstream(config_) << c;
  }
  void TearDown() override {
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }

  // Starts the daemon; false (with a failure) if it does not get to its loop.
  bool start(std::unique_ptr<DaemonProcess>& d, const std::string& n) {
    d = std::make_unique<DaemonProcess>(
        std::vector<std::string>{"--config", config_.string(), "--state-dir", (dir_ / ("state-" + n)).string()},
        dir_ / ("daemon-" + n + ".log"));
    if (d->pid() <= 0 || !d->wait_for_output("backends active", 60.0)) {
      ADD_FAILURE() << "the daemon did not start: " << d->output();
      return false;
    }
    EXPECT_NE(d->output().find("force_source=comedi"), std::string::npos) << d->output();
    return true;
  }
  // SIGTERM: it must still stop in the safe state.
  static void stop(DaemonProcess& d) {
    d.signal(SIGTERM);
    const int rc = d.wait_exit(20.0);
    EXPECT_EQ(rc, 0) << d.output();
    EXPECT_NE(d.output().find("stopped in the safe state"), std::string::npos) << d.output();
  }

  fs::path dir_;
  fs::path config_;
  std::string url_;
};

// Every record as CSV into the HIL output folder, with CNCFNN_HIL_DEBUG set.
void dump_csv(const std::vector<TimedStatus>& st, std::int64_t t0, const std::string& name) {
  const char* out = std::getenv("CNCFNN_HIL_OUT");
  if (out == nullptr || std::getenv("CNCFNN_HIL_DEBUG") == nullptr) return;
  std::ofstream csv(fs::path(out) / name);
  csv << "t_s,cycle,mode,force_raw_n,override_cmd_pct,feed_hold,supervisor_flags,sensor_faults,samples\n";
  for (const auto& x : st) {
    const auto& m = x.msg;
    csv << (m.t_ns - t0) / kS << ',' << m.cycle << ',' << int(m.mode) << ',' << m.force_raw_n << ','
        << m.override_cmd_pct << ',' << int(m.feed_hold) << ',' << m.supervisor_flags << ',' << m.sensor_faults << ','
        << m.samples << '\n';
  }
}

// The supervisor's reaction to a fault at t_fault: the first record with the
// fault bit, sensor_fault mode, the override at FMIN and the feed held.
void check_reaction(const std::vector<TimedStatus>& st, std::int64_t t_fault, std::uint32_t bit, const char* what) {
  const auto& sup = daemon::load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml").cycle.supervisor;
  std::int64_t t_bit = -1, t_mode = -1, t_hold = -1;
  bool ever_bit_before = false;
  for (const auto& r : st) {
    const auto& m = r.msg;
    if (m.t_ns < t_fault) {
      ever_bit_before = ever_bit_before || (static_cast<std::uint32_t>(m.sensor_faults) & bit) != 0;
      continue;
    }
    if (t_bit < 0 && (static_cast<std::uint32_t>(m.sensor_faults) & bit) != 0) t_bit = m.t_ns;
    if (t_mode < 0 && is_mode(m, SupervisorMode::kSensorFault)) t_mode = m.t_ns;
    if (t_hold < 0 && t_mode >= 0 && m.feed_hold) t_hold = m.t_ns;
  }
  std::printf("HIL-COMEDI %s: fault bit 0x%X after %.1f ms, sensor_fault mode after %.1f ms, feed hold after %.1f ms "
              "(supervisor: hold %.0f ms, ramp %.0f %%/s to FMIN %.0f %%, feed hold after %.0f ms)\n",
              what, bit, t_bit < 0 ? -1.0 : (t_bit - t_fault) / 1e6, t_mode < 0 ? -1.0 : (t_mode - t_fault) / 1e6,
              t_hold < 0 ? -1.0 : (t_hold - t_fault) / 1e6, sup.fault_hold_s * 1e3, sup.fault_ramp_pct_per_s,
              sup.override_min_pct, sup.fault_feed_hold_s * 1e3);
  EXPECT_FALSE(ever_bit_before) << what << ": the fault bit was set before the fault";
  ASSERT_GE(t_bit, 0) << what << ": the fault bit 0x" << std::hex << bit << " never showed";
  ASSERT_GE(t_mode, 0) << what << ": the supervisor never entered sensor_fault";
  ASSERT_GE(t_hold, 0) << what << ": the feed was never held";
  // From the fault's first record: hold + ramp + the feed-hold delay + 1 s for the VM.
  EXPECT_LE(t_hold - t_bit, static_cast<std::int64_t>((sup.fault_feed_hold_s + 1.0) * kS)) << what;
  // Held from then on (the shutdown on SIGTERM holds it too).
  bool released = false;
  for (const auto& r : st) released = released || (r.msg.t_ns > t_hold && !r.msg.feed_hold);
  EXPECT_FALSE(released) << what << ": the feed hold was released";
  EXPECT_LE(st.back().msg.override_cmd_pct, static_cast<int>(sup.override_min_pct)) << what;
}

TEST_F(DaemonOnComedi, ReadsTheWaveformAndFaultsReachTheSafeState) {
  LcmCapture cap(url_ + "&recv_buf_size=4194304");
  ASSERT_TRUE(cap.good()) << "LCM at " << url_ << " (multicast route on lo?)";

  // --- Run 1: the waveform, then an overrun.
  std::unique_ptr<DaemonProcess> d;
  ASSERT_TRUE(start(d, "1"));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::int64_t wave_from = hal::monotonic_ns();
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(kWavePeriods * kPeriodS * 1000)));
  const std::int64_t wave_to = hal::monotonic_ns();
  d->signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(kStopS * 1000)));
  const std::int64_t resumed = hal::monotonic_ns();
  d->signal(SIGCONT);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  stop(*d);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto run1 = cap.status_in_cycle_order();
  ASSERT_GT(run1.size(), 100u) << "too few records on LCM " << url_;

  // The waveform: |F| in the cutting plane = k * hypot(sawtooth, square).
  std::vector<std::pair<double, double>> wave;  // (t s, |F| N), one per cycle, newest sample
  std::uint32_t wave_faults = 0;
  int wave_cycles = 0, stale_cycles = 0;
  for (const auto& r : run1) {
    if (r.msg.t_ns < wave_from || r.msg.t_ns >= wave_to) continue;
    wave_faults |= static_cast<std::uint32_t>(r.msg.sensor_faults);
    ++wave_cycles;
    stale_cycles += (r.msg.sensor_faults & hal::kSensorFaultStale) != 0;
    if (r.msg.samples > 0) wave.emplace_back((r.msg.t_ns - wave_from) / kS, r.msg.force_raw_n);
  }
  // A loaded VM runs the 4 ms loop late, and comedi_test fills its buffer once
  // per jiffy: about 70 to 110 cycles a second bring scans there.
  ASSERT_GT(wave.size(), 40u);
  double lo = 1e9, hi = 0.0;
  for (const auto& [t, f] : wave) lo = std::min(lo, f), hi = std::max(hi, f);
  // Minima of the sawtooth's |value| (sqrt(F^2 - (A k)^2) < 20 % of A k): one cluster per period.
  const double ak = kAmplitudeV * kNPerV;
  std::vector<double> centres;
  double first = -1.0, last = -1.0;
  for (const auto& [t, f] : wave) {
    const double saw = std::sqrt(std::max(0.0, f * f - ak * ak));
    if (saw >= 0.2 * ak) continue;
    if (last >= 0.0 && t - last > kPeriodS / 4) {
      // (a cluster cut by the window's start, or its end: not pushed, its centre would be off)
      if (first > kPeriodS / 4) centres.push_back((first + last) / 2);
      first = -1.0;
    }
    if (first < 0.0) first = t;
    last = t;
  }
  // The period over all minima seen: their span over the number of periods in it
  // (counted with the median step, so that a minimum the loop missed does not count).
  std::vector<double> steps;
  for (std::size_t i = 1; i < centres.size(); ++i) steps.push_back(centres[i] - centres[i - 1]);
  std::sort(steps.begin(), steps.end());
  long n_periods = 0;
  double period = -1.0;
  if (!steps.empty()) {
    n_periods = std::lround((centres.back() - centres.front()) / steps[steps.size() / 2]);
    if (n_periods > 0) period = (centres.back() - centres.front()) / static_cast<double>(n_periods);
  }
  std::printf("HIL-COMEDI waveform: %zu cycles over %.2f s, |F| from %.2f N to %.2f N (expected %.2f N and %.2f N: "
              "A = %.3f V, k = %.0f N/V), period %.4f s (%zu minima over %ld periods, expected %.4f s), fault bits 0x%X "
              "(stale in %d of %d cycles)\n",
              wave.size(), (wave_to - wave_from) / kS, lo, hi, ak, std::sqrt(2.0) * ak, kAmplitudeV, kNPerV, period,
              centres.size(), n_periods, kPeriodS, wave_faults, stale_cycles, wave_cycles);
  // A stall of the emulation can starve the stream past the stale timeout:
  // that is the right verdict, but it must stay rare; nothing else may show.
  EXPECT_EQ(wave_faults & ~static_cast<std::uint32_t>(hal::kSensorFaultStale), 0u);
  EXPECT_LE(stale_cycles, wave_cycles / 10);
  EXPECT_NEAR(lo, ak, 0.03 * ak);
  EXPECT_NEAR(hi, std::sqrt(2.0) * ak, 0.05 * ak);  // the newest sample per cycle misses the very end
  EXPECT_GE(n_periods, kWavePeriods / 2);
  EXPECT_NEAR(period, kPeriodS, 0.03 * kPeriodS);

  dump_csv(run1, resumed, "comedi-run1.csv");
  // The overrun: read() said EPIPE after SIGCONT.
  check_reaction(run1, resumed, hal::kSensorFaultCounter, "overrun (SIGSTOP 1 s, 4 KiB buffer)");
  const std::string dmesg_cmd = "dmesg | grep -c 'buffer overrun' > " + (dir_ / "dmesg.txt").string();
  if (std::system(dmesg_cmd.c_str()) == 0) {
    std::printf("HIL-COMEDI kernel log lines 'buffer overrun': %s", read_all(dir_ / "dmesg.txt").c_str());
  }

  // --- Run 2 (its own capture: the cycle counter starts again): the device goes while streaming.
  LcmCapture cap2(url_ + "&recv_buf_size=4194304");
  ASSERT_TRUE(cap2.good());
  ASSERT_TRUE(start(d, "2"));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::int64_t removed = hal::monotonic_ns();
  const int rc = std::system("rmmod -f comedi_test");
  const std::int64_t rmmod_returned = hal::monotonic_ns();
  ASSERT_EQ(rc, 0) << "rmmod -f comedi_test failed";
  std::printf("HIL-COMEDI rmmod -f comedi_test returned after %.1f ms\n", (rmmod_returned - removed) / 1e6);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  stop(*d);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto run2 = cap2.status_in_cycle_order();
  ASSERT_GT(run2.size(), 100u);
  dump_csv(run2, removed, "comedi-run2.csv");
  // Before the removal the stream was good.
  std::uint32_t good_faults = 0;
  int good = 0;
  for (const auto& r : run2) {
    if (r.msg.t_ns < removed && r.msg.t_ns > removed - 500 * kMs) {
      good_faults |= static_cast<std::uint32_t>(r.msg.sensor_faults);
      good += r.msg.samples > 0;
    }
  }
  std::printf("HIL-COMEDI run 2 before the removal: %d cycles with scans in 0.5 s, fault bits 0x%X\n", good,
              good_faults);
  EXPECT_GT(good, 10);
  EXPECT_EQ(good_faults & ~static_cast<std::uint32_t>(hal::kSensorFaultStale), 0u);
  // The device goes inside rmmod's system call: the bus-off bit by its return (+0.5 s for the VM).
  std::int64_t t_busoff = -1;
  for (const auto& r : run2) {
    if (t_busoff < 0 && (r.msg.sensor_faults & hal::kSensorFaultBusOff) != 0) t_busoff = r.msg.t_ns;
  }
  std::printf("HIL-COMEDI device gone: bus-off bit %.1f ms after rmmod returned\n", (t_busoff - rmmod_returned) / 1e6);
  EXPECT_LE(t_busoff, rmmod_returned + 500 * kMs);
  check_reaction(run2, removed, hal::kSensorFaultBusOff, "device removed (rmmod -f comedi_test)");
}

}  // namespace
}  // namespace cncfnn::test
