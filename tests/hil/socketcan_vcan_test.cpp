// The SocketCAN backends over a real (virtual) CAN bus: needs vcan0 up, so it
// runs only through tests/hil/run-in-vm.sh (label hil). A raw socket in the
// test plays the dynamometer node and the FANUC gateway; can-utils' cansend
// and candump prove that frames made and read by other tools interoperate.

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"

namespace cncfnn::hal {
namespace {

constexpr std::int64_t kMs = 1000000;
const char* const kIface = "vcan0";

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
void sleep_ms(double ms) { std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int>(ms * 1000))); }

SocketCanConfig config() {
  SocketCanConfig c;
  c.interface = kIface;
  return c;
}

// A raw socket that sees every frame on the bus (no filter).
CanSocket peer_socket(std::vector<std::uint32_t> ids = {}) {
  CanSocket s;
  s.open(kIface, ids, false);
  return s;
}

// Reads the force source every ms until `want` samples arrived or `timeout_ms` passed.
std::vector<ForceSample> collect(SocketCanForceSource& src, std::size_t want, int timeout_ms,
                                 std::uint32_t* flags_seen = nullptr) {
  std::vector<ForceSample> got;
  ForceBlock b;
  const std::int64_t end = now_ns() + timeout_ms * kMs;
  while (got.size() < want && now_ns() < end) {
    (void)src.read(now_ns(), b);
    if (flags_seen) *flags_seen |= b.fault_flags;
    for (std::size_t i = 0; i < b.count; ++i) got.push_back(b.samples[i]);
    sleep_ms(1);
  }
  return got;
}

TEST(SocketCanVcan, ForceSourceReceivesPeerFrames) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  CanSocket peer = peer_socket();
  ASSERT_TRUE(peer.send(can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x10, 1})));
  std::uint8_t c = 0;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(peer.send(can::encode_force(0x110, c, {100.0 + i, -5.0, 300.0, false, false})));
    c = can::next_counter(c);
    sleep_ms(0.5);  // paced: CAN has no flow control (HIL-NOTES pitfall 5)
  }
  const auto got = collect(src, 20, 2000);
  ASSERT_EQ(got.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(got[i].fx_n, 100.0 + i);
  EXPECT_EQ(got[19].fz_n, 300.0);
  EXPECT_EQ(src.stats().rejected_total(), 0u);
  EXPECT_EQ(src.stats().frames_accepted, 21u);
}

TEST(SocketCanVcan, KernelFilterKeepsOtherIdsOut) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  CanSocket peer = peer_socket();
  for (std::uint32_t id : {0x111u, 0x555u, 0x000u, 0x130u}) {
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(peer.send(can::encode_force(id, 0, {})));
    sleep_ms(2);
  }
  can::Frame ext = can::encode_force(0x110, 0, {});
  ext.extended = true;  // 29-bit 0x110 is another ID
  ASSERT_TRUE(peer.send(ext));
  ASSERT_TRUE(peer.send(can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x10, 1})));
  ASSERT_TRUE(peer.send(can::encode_force(0x110, 0, {42.0, 0, 0, false, false})));
  const auto got = collect(src, 1, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].fx_n, 42.0);
  EXPECT_EQ(src.stats().unexpected_id, 0u);
  EXPECT_EQ(src.stats().rejected_total(), 0u);
}

TEST(SocketCanVcan, HandMadeCansendFramesAreAccepted) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  // The golden frames of docs/can-protocol.md, typed as a technician would.
  ASSERT_EQ(std::system("cansend vcan0 710#6405011078563412"), 0);
  ASSERT_EQ(std::system("cansend vcan0 110#AA03DC050FFF1F4E"), 0);
  const auto got = collect(src, 1, 2000);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].fx_n, 750.0);
  EXPECT_EQ(got[0].fy_n, -120.5);
  EXPECT_EQ(got[0].fz_n, 9999.5);
  // And a hand-made frame with a wrong CRC is rejected and counted.
  ASSERT_EQ(std::system("cansend vcan0 110#AB04DC050FFF1F4E"), 0);
  std::uint32_t flags = 0;
  EXPECT_TRUE(collect(src, 1, 200, &flags).empty());
  EXPECT_TRUE(flags & kSensorFaultCrc);
  EXPECT_EQ(src.stats().rejected[static_cast<std::size_t>(can::DecodeError::kCrc)], 1u);
}

TEST(SocketCanVcan, CandumpSeesTheDaemonsCommandFrames) {
  SocketCanCncInterface cnc(config());
  cnc.configure();
  cnc.activate();
  char path[] = "/tmp/cncfnn-candump-XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  const std::string cmd = std::string("timeout 20 candump -L -n 3 vcan0,120:7FF > ") + path + " &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  // Keep commanding until candump has its 3 frames (it needs a moment to bind).
  std::vector<std::string> lines;
  const std::int64_t end = now_ns() + 15000 * kMs;
  int sent = 0;
  while (now_ns() < end) {
    ASSERT_EQ(cnc.write(now_ns(), {87, false}), Status::kOk);
    ++sent;
    sleep_ms(20);
    std::ifstream in(path);
    lines.clear();
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    if (lines.size() >= 3) break;
  }
  std::remove(path);
  ASSERT_EQ(lines.size(), 3u) << "candump saw too few frames after " << sent << " commands";
  for (const std::string& l : lines) {
    // "(1700000000.123456) vcan0 120#7B20570000000000"
    const auto hash = l.find("120#");
    ASSERT_NE(hash, std::string::npos) << l;
    const std::string hex = l.substr(hash + 4, 16);
    can::Frame f;
    f.id = 0x120;
    f.dlc = 8;
    for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    can::OverridePayload p;
    std::uint8_t c = 0;
    ASSERT_EQ(can::decode_override(f, p, c), can::DecodeError::kNone) << l;
    EXPECT_EQ(p.override_pct, 87);
    EXPECT_TRUE(p.control_active);
  }
}

TEST(SocketCanVcan, CncInterfaceExchangesCommandAndStatus) {
  SocketCanCncInterface cnc(config());
  cnc.configure();
  cnc.activate();
  CanSocket gateway = peer_socket({0x120, 0x701});
  ASSERT_EQ(cnc.write(now_ns(), {93, false}), Status::kOk);  // command + first heartbeat
  int commands = 0;
  int heartbeats = 0;
  const std::int64_t end = now_ns() + 2000 * kMs;
  while ((commands < 1 || heartbeats < 1) && now_ns() < end) {
    can::Frame f;
    if (gateway.receive(f) != CanSocket::Rx::kFrame) {
      sleep_ms(1);
      continue;
    }
    std::uint8_t c = 0;
    if (f.id == 0x120) {
      can::OverridePayload p;
      ASSERT_EQ(can::decode_override(f, p, c), can::DecodeError::kNone);
      EXPECT_EQ(p.override_pct, 93);
      ++commands;
    } else if (f.id == 0x701) {
      can::HeartbeatPayload h;
      ASSERT_EQ(can::decode_heartbeat(f, h, c), can::DecodeError::kNone);
      EXPECT_EQ(h.node_id, 0x01);
      ++heartbeats;
    }
  }
  EXPECT_EQ(commands, 1);
  EXPECT_EQ(heartbeats, 1);

  ASSERT_TRUE(gateway.send(can::encode_heartbeat(0x720, 0, {can::NodeState::kOperational, 0x20, 5})));
  ASSERT_TRUE(gateway.send(can::encode_status(0x130, 0, {93, 1100, 1200, false, true, true})));
  CncState st;
  Status s = Status::kStale;
  const std::int64_t end2 = now_ns() + 2000 * kMs;
  while (st.applied_override_pct != 93 && now_ns() < end2) {
    s = cnc.read(now_ns(), st);
    sleep_ms(1);
  }
  EXPECT_EQ(s, Status::kOk);
  EXPECT_EQ(st.applied_override_pct, 93);
  EXPECT_EQ(st.actual_feed_mm_per_min, 1100.0);
  EXPECT_TRUE(st.cycle_running);
  EXPECT_TRUE(cnc.control_accepted());

  cnc.deactivate();  // hands the override back to the panel
  bool handed_back = false;
  const std::int64_t end3 = now_ns() + 2000 * kMs;
  while (!handed_back && now_ns() < end3) {
    can::Frame f;
    if (gateway.receive(f) != CanSocket::Rx::kFrame) {
      sleep_ms(1);
      continue;
    }
    can::OverridePayload p;
    std::uint8_t c = 0;
    if (f.id == 0x120 && can::decode_override(f, p, c) == can::DecodeError::kNone) handed_back = !p.control_active;
  }
  EXPECT_TRUE(handed_back);
}

TEST(SocketCanVcan, RefusedSendIsCountedAndReportedAsFault) {
  SocketCanCncInterface cnc(config());
  cnc.configure();
  cnc.activate();
  ASSERT_EQ(cnc.write(now_ns(), {100, false}), Status::kOk);
  ASSERT_EQ(std::system("ip link set vcan0 down"), 0);  // the driver refuses frames (ENETDOWN)
  const Status down = cnc.write(now_ns(), {100, false});
  ASSERT_EQ(std::system("ip link set vcan0 up"), 0);
  EXPECT_EQ(down, Status::kFault);
  EXPECT_GE(cnc.stats().tx_failed, 1u);
  EXPECT_EQ(cnc.write(now_ns(), {100, false}), Status::kOk);
}

TEST(SocketCanVcan, ErrorFramesOnTheBusAreReportedAndRecovered) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  CanSocket peer = peer_socket();
  ASSERT_TRUE(peer.send(can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x10, 1})));
  // vcan forwards an error-class frame like a controller driver would emit it.
  int raw = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(raw, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(kIface));
  ASSERT_EQ(bind(raw, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.len = CAN_ERR_DLC;
  ASSERT_EQ(write(raw, &err, sizeof err), static_cast<ssize_t>(sizeof err));
  close(raw);
  std::uint32_t flags = 0;
  (void)collect(src, 1, 300, &flags);
  EXPECT_TRUE(flags & kSensorFaultBusOff);
  EXPECT_EQ(src.stats().bus_off_events, 1u);
  ASSERT_TRUE(peer.send(can::encode_force(0x110, 0, {1.0, 0, 0, false, false})));
  EXPECT_EQ(collect(src, 1, 2000).size(), 1u);
  ForceBlock b;
  (void)src.read(now_ns(), b);
  EXPECT_FALSE(b.fault_flags & kSensorFaultBusOff);
  EXPECT_EQ(src.stats().bus_recoveries, 1u);
}

void advance_1ms(timespec& t) {
  t.tv_nsec += 1000000;
  if (t.tv_nsec >= 1000000000) {
    t.tv_nsec -= 1000000000;
    ++t.tv_sec;
  }
}

// The peer streams at 1 kHz, then goes silent; the loop reads every 1 ms.
TEST(SocketCanVcan, SilentStreamIsDetectedWithinTimeoutPlusTwoPeriods) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  std::atomic<std::int64_t> last_sent{0};
  std::atomic<bool> done{false};
  std::thread node([&] {
    CanSocket peer = peer_socket();
    (void)peer.send(can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x10, 1}));
    std::uint8_t c = 0;
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int i = 0; i < 200; ++i) {
      (void)peer.send(can::encode_force(0x110, c, {500.0, 0, 0, false, false}));
      last_sent = now_ns();
      c = can::next_counter(c);
      advance_1ms(next);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    done = true;
  });
  ForceBlock b;
  std::int64_t detected = 0;
  std::size_t samples = 0;
  int gaps_while_streaming = 0;  // the emulated node thread was late by > 5 ms
  bool stale_before = false;
  double max_gap_after_done_ms = 0.0;  // the loop's own stall once the node stopped
  std::int64_t prev_cycle = 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::int64_t end = now_ns() + 5000 * kMs;
  while (now_ns() < end) {
    const bool finished = done.load();
    const std::int64_t cycle = now_ns();
    if (finished && prev_cycle > 0) {
      max_gap_after_done_ms = std::max(max_gap_after_done_ms, static_cast<double>(cycle - prev_cycle) / kMs);
    }
    prev_cycle = cycle;
    const Status s = src.read(cycle, b);
    samples += b.count;
    const bool stale = s == Status::kStale && (b.fault_flags & kSensorFaultStale);
    if (stale && finished) {
      detected = now_ns();
      break;
    }
    if (stale && !stale_before && samples > 0) ++gaps_while_streaming;
    stale_before = stale;
    advance_1ms(next);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  node.join();
  ASSERT_GT(detected, 0) << "never detected";
  const double after_ms = static_cast<double>(detected - last_sent.load()) / kMs;
  std::printf("HIL-TIMING stale detection %.2f ms after the last frame (timeout 5 ms, 1 ms loop); "
              "%zu samples, %d stale gaps while streaming, loop stall %.1f ms\n",
              after_ms, samples, gaps_while_streaming, max_gap_after_done_ms);
  EXPECT_GE(after_ms, 5.0);  // never before the timeout
  // At most 2 loop periods after the timeout, plus the loop's own stall and
  // 20 ms for the node thread's (TCG emulation on a shared host).
  EXPECT_LE(after_ms, 5.0 + 2.0 + max_gap_after_done_ms + 20.0);
  EXPECT_GT(samples, 100u);
}

TEST(SocketCanVcan, RoundTripLatencyIsReported) {
  SocketCanForceSource src(config());
  src.configure();
  src.activate();
  CanSocket peer = peer_socket();
  (void)peer.send(can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x10, 1}));
  std::vector<double> us;
  std::uint8_t c = 0;
  ForceBlock b;
  for (int i = 0; i < 300; ++i) {
    const std::int64_t t0 = now_ns();
    ASSERT_TRUE(peer.send(can::encode_force(0x110, c, {1.0, 0, 0, false, false})));
    c = can::next_counter(c);
    while (true) {
      (void)src.read(now_ns(), b);
      if (b.count > 0) break;
      if (now_ns() - t0 > 500 * kMs) FAIL() << "frame " << i << " lost";
    }
    us.push_back(static_cast<double>(now_ns() - t0) / 1000.0);
  }
  std::sort(us.begin(), us.end());
  std::printf("HIL-TIMING send->read latency over vcan: p50 %.0f us, p99 %.0f us, max %.0f us (n=%zu)\n",
              us[us.size() / 2], us[us.size() * 99 / 100], us.back(), us.size());
  EXPECT_EQ(src.stats().rejected_total(), 0u);
}

}  // namespace
}  // namespace cncfnn::hal
