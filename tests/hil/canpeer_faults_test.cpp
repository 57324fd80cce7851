// Closed loop over vcan against the bus peer process (tools/cncfnn-canpeer):
// the SocketCAN backends in a 1 ms loop with a small integral force
// controller regulate the peer's simulated cut, then every injected fault is
// detected, the override never rises while the data is bad, and the stream
// recovers. Prints the measured detection and recovery times (HIL-TIMING).
//
// This tests the HAL objects in a loop of its own; cncfnnd itself over the
// bus is tests/hil/daemon_canpeer_test.cpp.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"
#include "tests/hil/hil_checks.hpp"
#include "tests/hil/peer_process.hpp"

namespace cncfnn::hal {
namespace {

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kS = 1000000000;
constexpr double kReferenceN = 600.0;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kS + ts.tv_nsec;
}

struct Window {
  const char* name;
  std::string spec;     // --fault value without start/duration
  double start_s;
  double duration_s;
  bool cnc_side;        // detected by the CNC interface instead of the force source
  std::uint32_t expect; // fault bits expected during the window (any of them)
  double limit_ms;      // detection bound: timeout (if any) + 2 loop periods (+ emulation slack)
};

struct Cycle {
  double t_s;
  Status force_status;
  std::uint32_t force_flags;
  Status cnc_status;
  std::uint32_t cnc_flags;
  int override_pct;
  double fx_n;
};

using test::finish_peer;
using test::spawn_peer;

// One attempt; returns the longest stall of the emulation seen (loop or peer), ms.
double run_fault_scenario(test::Checks& checks) {
  double stall = 0.0;
  SocketCanConfig cfg;
  cfg.interface = "vcan0";
  // Faults one after another, 0.9 s apart, after 5 s of regulation through the
  // peer's depth step (2 s .. 4 s).
  std::vector<Window> windows = {
      // A force frame is due every 1 ms; the force timeout is 5 ms, the status timeout 20 ms.
      {"silent", "silent", 5.0, 0.3, false, kSensorFaultStale, 5 + 2},
      {"corrupt-crc", "corrupt-crc", 5.9, 0.3, false, kSensorFaultCrc, 1 + 2},
      {"freeze-counter", "freeze-counter", 6.8, 0.3, false, kSensorFaultCounter, 1 + 2},
      {"out-of-range", "out-of-range", 7.7, 0.3, false, kSensorFaultRange, 1 + 2},
      {"babble", "babble,id=0x110,rate=20", 8.6, 0.3, false, kSensorFaultCrc, 1 + 2},
      {"drop-90%", "drop,share=0.9", 9.5, 0.3, false, kSensorFaultStale | kSensorFaultCounter, 5 + 2},
      {"delay-50ms", "delay,delay=0.05", 10.4, 0.3, false, kSensorFaultStale, 5 + 2},
      {"gateway-silent", "silent,node=gateway", 11.3, 0.3, true, kSensorFaultStale, 20 + 2},
  };
  const double total_s = 12.2;

  SocketCanForceSource force(cfg);
  SocketCanCncInterface cnc(cfg);
  force.configure();
  cnc.configure();

  const std::int64_t t0 = now_ns() + 500 * kMs;  // the peer's t = 0, shared clock
  // The profile plant: its gain (7.5 N per % override) is what this test's
  // integral controller is tuned for.
  std::vector<std::string> args = {CNCFNN_CANPEER_PATH, "--plant", "profile", "--interface", "vcan0", "--duration",
                                   std::to_string(total_s), "--start-at-ns", std::to_string(t0)};
  for (const auto& w : windows) {
    args.push_back("--fault");
    args.push_back(w.spec + ",start=" + std::to_string(w.start_s) + ",duration=" + std::to_string(w.duration_s));
  }
  const test::PeerProcess peer = spawn_peer(args);
  if (!(peer.pid > 0)) {
    HIL_CHECK(checks, false) << "could not start " << CNCFNN_CANPEER_PATH;
    return stall;
  }

  timespec next{};
  next.tv_sec = static_cast<time_t>(t0 / kS);
  next.tv_nsec = static_cast<long>(t0 % kS);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  force.activate();
  cnc.activate();

  std::vector<Cycle> log;
  log.reserve(static_cast<std::size_t>(total_s * 1000) + 100);
  double override_pct = 100.0;
  double fx_filtered = 0.0;
  bool have_force = false;
  std::int64_t last_good_ns = 0;
  const double ki = 0.5;  // %/(N s): crossover about 4 rad/s on 7.5 N/%
  ForceBlock block;
  CncState state;
  while (true) {
    const std::int64_t now = now_ns();
    const double t_s = static_cast<double>(now - t0) / kS;
    if (t_s > total_s - 0.05) break;
    const Status fs = force.read(now, block);
    const Status cs = cnc.read(now, state);
    double fx = 0.0;
    for (std::size_t i = 0; i < block.count; ++i) fx += block.samples[i].fx_n;
    if (block.count > 0) fx /= static_cast<double>(block.count);
    const bool good = fs == Status::kOk && cs == Status::kOk;
    if (good) {
      // Integrate over the real elapsed time: cycles lost to emulation stalls
      // must not slow the controller down (capped so a stall is not a jump).
      const double dt_s = have_force ? std::min(static_cast<double>(now - last_good_ns) / kS, 0.02) : 0.001;
      const double alpha = std::min(1.0, dt_s / 0.025);  // 25 ms low-pass over the tooth ripple
      fx_filtered = have_force ? fx_filtered + (fx - fx_filtered) * alpha : fx;
      have_force = true;
      last_good_ns = now;
      override_pct = std::clamp(override_pct + ki * (kReferenceN - fx_filtered) * dt_s, 10.0, 150.0);
    }
    // On any fault: hold (never raise). The daemon's supervisor does more.
    const int cmd = static_cast<int>(std::lround(override_pct));
    (void)cnc.write(now, {cmd, false});
    log.push_back({t_s, fs, block.fault_flags, cs, cnc.last_fault_flags(), cmd, fx_filtered});
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  cnc.deactivate();
  double peer_stall_ms = 0.0;
  std::string peer_out;
  const int wstatus = finish_peer(peer, peer_stall_ms, &peer_out);
  HIL_CHECK(checks, WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) << "peer exit status " << wstatus;
  stall = peer_stall_ms;
  for (std::size_t i = 1; i < log.size(); ++i) stall = std::max(stall, (log[i].t_s - log[i - 1].t_s) * 1000);
  if (!(peer_stall_ms >= 0.0)) {
    HIL_CHECK(checks, false) << "the peer did not report its stalls";
    return stall;
  }

  auto mean_force = [&](double a, double b) {
    double s = 0;
    int n = 0;
    for (const auto& c : log) {
      if (c.t_s >= a && c.t_s < b) {
        s += c.fx_n;
        ++n;
      }
    }
    return n ? s / n : 0.0;
  };
  const char* mode = std::getenv("CNCFNN_HIL_RUN_MODE");
  const bool on_can_host = mode && std::string(mode) == "host";
  // Loop stalls under emulation disturb the regulation: 15 % there, 5 % on a
  // CAN host. A window in which the guest did not run the peer (it produced
  // under half its samples, on the guest's clock) says nothing about the
  // regulation: void, not failed.
  const double tolerance = on_can_host ? 0.05 : 0.15;
  for (const double a : {1.5, 3.5}) {
    const double f = mean_force(a, a + 0.5);
    const long produced = test::peer_samples_produced(peer_out, 1000.0, a, a + 0.5);
    const bool starved = !on_can_host && produced < 250;
    std::printf("HIL-TIMING regulation: mean force %.0f N at %.1f-%.1f s (reference %.0f N, depth doubled at 2-4 s); "
                "peer produced %ld of 500 samples%s\n",
                f, a, a + 0.5, kReferenceN, produced, starved ? ": VOID (the guest stalled)" : "");
    HIL_CHECK(checks, produced >= 0) << "the peer did not report the samples it skipped";
    if (!starved) {
      HIL_CHECK(checks, std::abs(f - kReferenceN) <= tolerance * kReferenceN) << f << " N at " << a << " s";
    }
  }

  if (std::getenv("CNCFNN_HIL_DEBUG")) {
    Status last = Status::kOk;
    std::uint32_t last_flags = 0;
    for (const auto& c : log) {
      if (c.force_status != last || c.force_flags != last_flags) {
        std::printf("DBG t=%.4f force status %d flags 0x%03x\n", c.t_s, static_cast<int>(c.force_status), c.force_flags);
        last = c.force_status;
        last_flags = c.force_flags;
      }
    }
  }
  // Under TCG emulation on a shared host a process can stall for tens of ms
  // (HIL-NOTES: frame latency up to 145 ms on a loaded host). Added to the
  // bound: the loop's own longest stall between the fault's start and its
  // detection (a stalled loop cannot detect anything) and the peer's longest
  // stall in the run (a stalled peer sends its faulty frames late), plus 5 ms.
  // On a host with CAN neither is added: + 1 ms.
  const double slack_ms = on_can_host ? 1.0 : 5.0 + peer_stall_ms;
  std::printf("HIL-TIMING run mode %s, peer's longest stall %.1f ms, detection slack %.1f ms\n",
              mode ? mode : "unknown", peer_stall_ms, slack_ms);
  for (const auto& w : windows) {
    const double end_s = w.start_s + w.duration_s;
    double detect_s = -1.0;
    double recover_s = -1.0;
    std::uint32_t seen = 0;
    int ok_run = 0;
    double first_ok_s = 0.0;
    double max_gap_ms = 0.0;  // the loop's longest cycle gap before detection (stall)
    double recover_gap_ms = 0.0;  // the same while recovering
    double prev_t = -1.0;
    int rises = 0;  // cycles in which the override rose while the backend reported a fault
    int prev_override = -1;
    for (const auto& c : log) {
      const std::uint32_t flags = w.cnc_side ? c.cnc_flags : c.force_flags;
      const Status st = w.cnc_side ? c.cnc_status : c.force_status;
      if (c.t_s >= w.start_s) {
        if (detect_s < 0 && prev_t >= 0) max_gap_ms = std::max(max_gap_ms, (c.t_s - prev_t) * 1000);
        if (c.t_s < end_s + 0.2) seen |= flags;
        if (detect_s < 0 && (flags & w.expect)) detect_s = c.t_s - w.start_s;
        // Faulted = fault bits set (kStale without bits only means no new
        // sample in this cycle: loop and node are not phase-locked).
        const bool faulted = flags != 0 || st == Status::kFault || st == Status::kNotActive;
        if (detect_s >= 0 && recover_s < 0 && faulted && prev_override >= 0 && c.override_pct > prev_override) {
          ++rises;
        }
        if (c.t_s >= end_s && recover_s < 0) {
          if (prev_t >= end_s) recover_gap_ms = std::max(recover_gap_ms, (c.t_s - prev_t) * 1000);
          ok_run = faulted ? 0 : ok_run + 1;
          if (ok_run == 1) first_ok_s = c.t_s;
          if (ok_run >= 10) recover_s = first_ok_s - end_s;  // first of 10 fault-free cycles in a row
        }
      }
      prev_override = c.override_pct;
      prev_t = c.t_s;
    }
    std::printf("HIL-TIMING fault %-15s detected after %6.1f ms (bound %3.0f + slack), recovered %6.1f ms after "
                "it ended, flags 0x%03x, override rises while faulted: %d, loop stall before detection %.1f ms\n",
                w.name, detect_s * 1000, w.limit_ms, recover_s * 1000, seen, rises, max_gap_ms);
    const double limit_ms = w.limit_ms + (on_can_host ? 0.0 : max_gap_ms) + slack_ms;
    HIL_CHECK(checks, detect_s >= 0.0) << w.name << " not detected";
    HIL_CHECK(checks, detect_s * 1000 <= limit_ms)
        << w.name << " after " << detect_s * 1000 << " ms, bound " << limit_ms;
    // Recovery on the guest's clock: time in which the guest did not run the
    // peer (the samples it skipped after the fault's end: 1 ms each) does not
    // count, nor this loop's own longest gap. A run that ended before the
    // peer produced 250 samples after the fault is void for the recovery.
    const double run_end_s = total_s - 0.05;
    const long produced_after = test::peer_samples_produced(peer_out, 1000.0, end_s, run_end_s);
    if (!on_can_host && recover_s < 0.0 && produced_after < 250) {
      std::printf("HIL-TIMING fault %-15s recovery VOID: the peer produced %ld samples after it ended (the guest "
                  "stalled)\n", w.name, produced_after);
    } else {
      HIL_CHECK(checks, recover_s >= 0.0) << w.name << " did not recover";
      double starved_ms = 0.0;
      if (!on_can_host && recover_s >= 0.0) {
        const long produced = test::peer_samples_produced(peer_out, 1000.0, end_s, end_s + recover_s);
        starved_ms = std::max(0.0, recover_s * 1000 - static_cast<double>(produced)) + recover_gap_ms + 5.0;
      }
      HIL_CHECK(checks, recover_s * 1000 - starved_ms <= 200.0)
          << w.name << " recovered after " << recover_s << " s, of which " << starved_ms << " ms starved";
    }
    HIL_CHECK(checks, rises == 0) << w.name << ": override rose " << rises << " times during the fault";
  }
  std::printf("HIL-TIMING force source: accepted %llu, rejected %llu, lost %llu, timeouts %llu, budget hits %llu\n",
              static_cast<unsigned long long>(force.stats().frames_accepted),
              static_cast<unsigned long long>(force.stats().rejected_total()),
              static_cast<unsigned long long>(force.stats().frames_lost),
              static_cast<unsigned long long>(force.stats().stream_timeouts),
              static_cast<unsigned long long>(force.stats().rx_budget_hits));
  return stall;
}

TEST(CanPeerHil, LoopRegulatesAndEveryInjectedFaultIsDetectedAndRecovered) {
  const char* mode = std::getenv("CNCFNN_HIL_RUN_MODE");
  test::run_with_one_repeat_if_starved("HIL-TIMING", mode && std::string(mode) == "host", 100.0,
                                       [](int, test::Checks& checks) { return run_fault_scenario(checks); });
}

// The peer with the simulated machine (sim::MachineModel of the paper's
// scenario): cutting force arrives over the bus, an override command is
// applied with the FANUC timing and shows in the status frames and the force.
//
// Under TCG on a loaded host the guest does not run all the time: its
// CLOCK_MONOTONIC goes on while the peer (which then skips the samples it
// never measured) or this loop does nothing. Each window is therefore judged
// on the guest's own clock against what the peer actually produced in it
// (its skipped_spans) and this loop's own gaps: a window where the guest
// stalled (the peer produced fewer than kMinSamples, or this loop stood still
// for more than kVoidStallMs) is void, not failed; in any other window most
// of what was produced must arrive and be accepted, whatever the load.
constexpr long kMinSamples = 50;          // enough for a mean over the tooth ripple
constexpr double kVoidStallMs = 100.0;    // beyond this the socket queue may overflow

struct SampleWindow {
  const char* name;
  double a_s;
  double b_s;
  double sum_n = 0.0;        // |Fxy| of the samples read in the window
  long samples = 0;
  long accepted = 0;         // frames accepted (block overflows included)
  double loop_gap_ms = 0.0;  // this loop's longest gap in the window
  bool contains(double t_s) const { return t_s >= a_s && t_s < b_s; }
};

TEST(CanPeerHil, MachinePlantFollowsOverrideCommandsOverTheBus) {
  SocketCanConfig cfg;
  cfg.interface = "vcan0";
  SocketCanForceSource force(cfg);
  SocketCanCncInterface cnc(cfg);
  force.configure();
  cnc.configure();
  const double total_s = 4.0;
  // The machine model (scenario, materials) takes a while to build in a loaded VM.
  const std::int64_t t0 = now_ns() + 1500 * kMs;
  const test::PeerProcess peer = spawn_peer({CNCFNN_CANPEER_PATH, "--plant", "machine", "--path-start-mm", "12", "--ad-scan-rate", "2000",
                                 "--interface", "vcan0", "--duration", std::to_string(total_s), "--start-at-ns",
                                 std::to_string(t0)});
  ASSERT_GT(peer.pid, 0);
  timespec next{};
  next.tv_sec = static_cast<time_t>(t0 / kS);
  next.tv_nsec = static_cast<long>(t0 % kS);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  force.activate();
  cnc.activate();
  ForceBlock block;
  CncState state;
  SampleWindow windows[2] = {{"100 %", 1.5, 2.0}, {"50 %", 3.5, total_s - 0.05}};
  double applied_after_ms = -1.0;
  double feed_full = 0.0, feed_half = 0.0;
  const double command_at_s = 2.0;
  double prev_t_s = 0.0;
  std::uint64_t accepted_before = 0;
  while (true) {
    const std::int64_t now = now_ns();
    const double t_s = static_cast<double>(now - t0) / kS;
    if (t_s > total_s - 0.05) break;
    (void)force.read(now, block);
    const Status cs = cnc.read(now, state);
    const std::uint64_t accepted = force.stats().frames_accepted;
    for (auto& w : windows) {
      if (!w.contains(t_s)) continue;
      for (std::size_t i = 0; i < block.count; ++i) w.sum_n += std::hypot(block.samples[i].fx_n, block.samples[i].fy_n);
      w.samples += static_cast<long>(block.count);
      w.accepted += static_cast<long>(accepted - accepted_before);
      w.loop_gap_ms = std::max(w.loop_gap_ms, (t_s - prev_t_s) * 1000);
    }
    accepted_before = accepted;
    prev_t_s = t_s;
    if (cs == Status::kOk && t_s < command_at_s) feed_full = state.actual_feed_mm_per_min;
    if (cs == Status::kOk && t_s >= 3.5) feed_half = state.actual_feed_mm_per_min;
    if (t_s >= command_at_s && applied_after_ms < 0 && state.applied_override_pct == 50) {
      applied_after_ms = (t_s - command_at_s) * 1000;
    }
    (void)cnc.write(now, {t_s < command_at_s ? 100 : 50, false});
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  double peer_stall_ms = 0.0;
  std::string peer_out;
  const int wstatus = finish_peer(peer, peer_stall_ms, &peer_out);
  EXPECT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0) << "peer exit status " << wstatus;
  const char* mode = std::getenv("CNCFNN_HIL_RUN_MODE");
  const bool on_can_host = mode && std::string(mode) == "host";
  bool usable[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    const SampleWindow& w = windows[k];
    const long produced = test::peer_samples_produced(peer_out, 1000.0, w.a_s, w.b_s);
    ASSERT_GE(produced, 0) << "the peer did not report the samples it skipped: " << peer_out;
    const bool starved = !on_can_host && (produced < kMinSamples || w.loop_gap_ms > kVoidStallMs);
    std::printf("HIL-TIMING machine plant, window %s (%.2f-%.2f s): peer produced %ld of %.0f samples, %ld accepted, "
                "%ld read; this loop's longest gap %.1f ms%s\n",
                w.name, w.a_s, w.b_s, produced, (w.b_s - w.a_s) * 1000, w.accepted, w.samples, w.loop_gap_ms,
                starved ? ": VOID (the guest stalled)" : "");
    if (starved) continue;
    // What was produced arrives: half of it, since a peer running behind
    // sends up to 8 samples and one step late, which shifts frames across
    // the window's edges; a real loss (rejected or undelivered frames) is
    // most of them.
    EXPECT_GE(w.accepted, produced / 2) << "window " << w.name << ": " << w.accepted << " of " << produced
                                              << " produced samples accepted";
    EXPECT_GE(w.samples, kMinSamples) << "window " << w.name;
    usable[k] = w.samples >= kMinSamples;
  }
  std::printf("HIL-TIMING machine plant: feed %.0f -> %.0f mm/min; 50 %% reported applied %.1f ms after the command; "
              "%llu frames rejected; peer's longest stall %.1f ms\n",
              feed_full, feed_half, applied_after_ms, static_cast<unsigned long long>(force.stats().rejected_total()),
              peer_stall_ms);
  if (usable[0] && usable[1]) {
    const double full = windows[0].sum_n / static_cast<double>(windows[0].samples);
    const double half = windows[1].sum_n / static_cast<double>(windows[1].samples);
    std::printf("HIL-TIMING machine plant: mean |Fxy| %.0f N at 100 %%, %.0f N at 50 %%\n", full, half);
    EXPECT_GT(full, 50.0);
    // At half the feed per tooth the model's mean force is about 0.78 of the
    // full one; the samples a starved peer did produce shift that (0.76-0.81
    // seen under a CPU hog), an override that was not applied gives 1.
    EXPECT_LT(half, 0.9 * full);
  }
  // The feed the status reports needs the machine to have run up to then.
  if (usable[0]) {
    EXPECT_NEAR(feed_full, 140.0, 3.0);
  }
  if (usable[1]) {
    EXPECT_NEAR(feed_half, 70.0, 3.0);
  }
  // One PMC scan (8 ms) to latch, one status period (8 ms) to report, frame
  // latency; in the VM plus the peer's longest stall (a stalled peer latches
  // late) and 1 s of emulation slack.
  EXPECT_GE(applied_after_ms, 0.0);
  EXPECT_LE(applied_after_ms, on_can_host ? 8.0 + 8.0 + 2.0 + 2.0 : 1000.0 + peer_stall_ms);
}

}  // namespace
}  // namespace cncfnn::hal
