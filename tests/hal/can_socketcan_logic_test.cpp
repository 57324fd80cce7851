// The SocketCAN backends' frame checks, timeouts and bus-state handling,
// driven through process() without a CAN kernel (the socket path itself is
// tested over vcan in tests/hil/).

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "hal/socketcan_cnc_interface.hpp"
#include "hal/socketcan_force_source.hpp"

// Counts allocations to prove the real-time path allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cncfnn::hal {
namespace {

constexpr std::int64_t kMs = 1000000;

CanRxEntry data(const can::Frame& f) { return {f, false}; }
CanRxEntry error_frame(std::uint32_t cls, std::uint8_t ctrl = 0) {
  CanRxEntry e;
  e.error_frame = true;
  e.frame.id = cls;
  e.frame.data[1] = ctrl;
  return e;
}

can::Frame force(std::uint8_t counter, double fx = 750.0, bool overload = false, bool reset = false) {
  return can::encode_force(0x110, counter, {fx, 10.0, 20.0, overload, reset});
}
can::Frame heartbeat(std::uint8_t counter, std::uint8_t node = 0x10,
                     can::NodeState state = can::NodeState::kOperational) {
  return can::encode_heartbeat(0x700u + node, counter, {state, node, 0});
}

class ForceSourceLogic : public ::testing::Test {
 protected:
  ForceSourceLogic() : src_(SocketCanConfig{}) { src_.activate_without_socket(0); }
  Status feed(std::vector<CanRxEntry> frames, std::int64_t now) { return src_.process(frames, now, block_); }
  SocketCanForceSource src_;
  ForceBlock block_;
};

TEST_F(ForceSourceLogic, ValidFramesBecomeSamplesInOrder) {
  EXPECT_EQ(feed({data(force(0, 100.0)), data(force(1, 200.0)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  ASSERT_EQ(block_.count, 2u);
  EXPECT_EQ(block_.samples[0].fx_n, 100.0);
  EXPECT_EQ(block_.samples[1].fx_n, 200.0);
  EXPECT_EQ(block_.samples[1].fz_n, 20.0);
  EXPECT_EQ(block_.fault_flags, 0u);
  EXPECT_EQ(block_.t_ns, 1 * kMs);
  EXPECT_EQ(src_.stats().frames_accepted, 3u);
}

TEST_F(ForceSourceLogic, NoFrameWithinTimeoutIsStaleWithoutFlag) {
  ASSERT_EQ(feed({data(force(0)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  EXPECT_EQ(feed({}, 5 * kMs), Status::kStale);
  EXPECT_EQ(block_.fault_flags, 0u);
}

TEST_F(ForceSourceLogic, NoFramePastTimeoutSetsStaleFlagOnce) {
  ASSERT_EQ(feed({data(force(0)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  EXPECT_EQ(feed({}, 6 * kMs + 1), Status::kStale);  // 5 ms timeout after the last frame
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultStale));
  EXPECT_EQ(feed({}, 7 * kMs), Status::kStale);
  EXPECT_EQ(src_.stats().stream_timeouts, 1u);
}

TEST_F(ForceSourceLogic, NothingEverReceivedIsStaleAfterTimeoutFromActivation) {
  EXPECT_EQ(feed({}, 5 * kMs), Status::kStale);
  EXPECT_EQ(block_.fault_flags, 0u);
  EXPECT_EQ(feed({}, 5 * kMs + 1), Status::kStale);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultStale));
}

TEST_F(ForceSourceLogic, RecoversAfterStaleWhateverTheCounter) {
  ASSERT_EQ(feed({data(force(0)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  ASSERT_EQ(feed({}, 20 * kMs), Status::kStale);
  EXPECT_EQ(feed({data(force(9)), data(heartbeat(1))}, 21 * kMs), Status::kOk);
  EXPECT_EQ(block_.count, 1u);
}

TEST_F(ForceSourceLogic, CorruptCrcIsRejectedCountedAndFlagged) {
  can::Frame bad = force(1);
  bad.data[0] ^= 0x01;
  EXPECT_EQ(feed({data(force(0)), data(bad), data(heartbeat(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.count, 1u);  // the good sample is still delivered
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultCrc));
  EXPECT_EQ(src_.stats().rejected[static_cast<std::size_t>(can::DecodeError::kCrc)], 1u);
}

TEST_F(ForceSourceLogic, FrozenCounterIsRejected) {
  EXPECT_EQ(feed({data(force(4)), data(force(4)), data(force(4)), data(heartbeat(0))}, 1 * kMs),
            Status::kFault);
  EXPECT_EQ(block_.count, 1u);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultCounter));
  EXPECT_EQ(src_.stats().counter_repeated, 2u);
}

TEST_F(ForceSourceLogic, FrozenCounterAloneEndsInStale) {
  ASSERT_EQ(feed({data(force(4)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  for (std::int64_t t = 2; t <= 6; ++t) EXPECT_EQ(feed({data(force(4))}, t * kMs), Status::kFault);
  EXPECT_EQ(feed({data(force(4))}, 7 * kMs), Status::kStale);
  EXPECT_TRUE(block_.fault_flags & kSensorFaultStale);
  EXPECT_TRUE(block_.fault_flags & kSensorFaultCounter);
}

TEST_F(ForceSourceLogic, SmallGapIsAcceptedAndCountedAsLost) {
  EXPECT_EQ(feed({data(force(0)), data(force(3)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  EXPECT_EQ(block_.count, 2u);
  EXPECT_EQ(src_.stats().frames_lost, 2u);
}

TEST_F(ForceSourceLogic, OutOfRangeIsRejectedAsRange) {
  EXPECT_EQ(feed({data(force(0, 6000.0)), data(heartbeat(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.count, 0u);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultRange));
}

TEST_F(ForceSourceLogic, AmplifierOverloadDeliversSampleFlaggedRail) {
  EXPECT_EQ(feed({data(force(0, 750.0, true)), data(heartbeat(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.count, 1u);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultRail));
}

TEST_F(ForceSourceLogic, AmplifierResetWithholdsSample) {
  EXPECT_EQ(feed({data(force(0, 750.0, false, true)), data(heartbeat(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.count, 0u);
  EXPECT_EQ(src_.stats().node_not_ready, 1u);
}

TEST_F(ForceSourceLogic, TruncatedFrameIsFrameFault) {
  can::Frame f = force(0);
  f.dlc = 6;
  EXPECT_EQ(feed({data(f), data(heartbeat(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultFrame));
}

TEST_F(ForceSourceLogic, MissingHeartbeatMakesStreamStale) {
  std::int64_t t = 0;
  std::uint8_t c = 0;
  ASSERT_EQ(feed({data(force(c)), data(heartbeat(0))}, t), Status::kOk);
  for (t = 1 * kMs; t <= 350 * kMs; t += kMs) {
    c = can::next_counter(c);
    ASSERT_EQ(feed({data(force(c))}, t), Status::kOk) << t;
  }
  c = can::next_counter(c);
  EXPECT_EQ(feed({data(force(c))}, 351 * kMs), Status::kStale);
  EXPECT_EQ(block_.count, 1u);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultStale));
}

TEST_F(ForceSourceLogic, HeartbeatOfAnotherNodeIsRejected) {
  can::Frame hb = can::encode_heartbeat(0x710, 0, {can::NodeState::kOperational, 0x22, 0});
  EXPECT_EQ(feed({data(force(0)), data(hb)}, 1 * kMs), Status::kFault);
  EXPECT_EQ(src_.stats().wrong_node, 1u);
}

TEST_F(ForceSourceLogic, NodeFaultStateWithholdsSamplesUntilOperational) {
  EXPECT_EQ(feed({data(heartbeat(0, 0x10, can::NodeState::kFault)), data(force(0))}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.count, 0u);
  EXPECT_EQ(feed({data(force(1))}, 2 * kMs), Status::kFault);
  EXPECT_EQ(feed({data(heartbeat(1)), data(force(2))}, 3 * kMs), Status::kOk);
  EXPECT_EQ(block_.count, 1u);
}

TEST_F(ForceSourceLogic, BusOffIsHeldUntilAValidFrame) {
  EXPECT_EQ(feed({error_frame(CAN_ERR_BUSOFF)}, 1 * kMs), Status::kFault);
  EXPECT_TRUE(block_.fault_flags & kSensorFaultBusOff);
  EXPECT_EQ(feed({}, 2 * kMs), Status::kFault);
  EXPECT_TRUE(block_.fault_flags & kSensorFaultBusOff);
  EXPECT_EQ(feed({data(force(0)), data(heartbeat(0))}, 3 * kMs), Status::kOk);
  EXPECT_EQ(src_.stats().bus_off_events, 1u);
  EXPECT_EQ(src_.stats().bus_recoveries, 1u);
}

TEST_F(ForceSourceLogic, ErrorPassiveClearsOnControllerActive) {
  EXPECT_EQ(feed({error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE)}, 1 * kMs), Status::kFault);
  EXPECT_EQ(block_.fault_flags, static_cast<std::uint32_t>(kSensorFaultBusErrorPassive));
  EXPECT_EQ(feed({error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE)}, 2 * kMs), Status::kStale);
  EXPECT_EQ(block_.fault_flags, 0u);
}

TEST_F(ForceSourceLogic, RestartedErrorFrameClearsBusOff) {
  (void)feed({error_frame(CAN_ERR_BUSOFF)}, 1 * kMs);
  EXPECT_EQ(feed({error_frame(CAN_ERR_RESTARTED)}, 2 * kMs), Status::kStale);
  EXPECT_EQ(block_.fault_flags, 0u);
}

TEST_F(ForceSourceLogic, FullBlockKeepsTheNewestSamples) {
  std::vector<CanRxEntry> frames;
  std::uint8_t c = 0;
  for (int i = 0; i < 70; ++i) {
    frames.push_back(data(force(c, i)));
    c = can::next_counter(c);
  }
  frames.push_back(data(heartbeat(0)));
  EXPECT_EQ(feed(frames, 1 * kMs), Status::kOk);
  ASSERT_EQ(block_.count, kMaxForceSamplesPerBlock);
  EXPECT_EQ(block_.samples[0].fx_n, 6.0);
  EXPECT_EQ(block_.samples[63].fx_n, 69.0);
  EXPECT_EQ(src_.stats().block_overflows, 6u);
}

TEST_F(ForceSourceLogic, SamplesAreStampedOverTheTimeSinceThePreviousRead) {
  ASSERT_EQ(feed({data(force(0)), data(heartbeat(0))}, 1 * kMs), Status::kOk);
  EXPECT_EQ(block_.samples[0].t_ns, 1 * kMs);
  ASSERT_EQ(feed({data(force(1)), data(force(2)), data(force(3)), data(force(4))}, 5 * kMs), Status::kOk);
  ASSERT_EQ(block_.count, 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(block_.samples[i].t_ns, static_cast<std::int64_t>(2 + i) * kMs);
  // A late read: 100 frames over 100 ms, the newest 64 kept at their own
  // times, the 36 that overflowed leave a gap after the previous sample.
  std::vector<CanRxEntry> frames;
  std::uint8_t c = 5;
  for (int i = 0; i < 100; ++i) {
    frames.push_back(data(force(c)));
    c = can::next_counter(c);
  }
  ASSERT_EQ(feed(frames, 105 * kMs), Status::kOk);
  ASSERT_EQ(block_.count, kMaxForceSamplesPerBlock);
  EXPECT_EQ(block_.samples[0].t_ns, 42 * kMs);
  EXPECT_EQ(block_.samples[63].t_ns, 105 * kMs);
}

TEST_F(ForceSourceLogic, NotActiveAfterDeactivate) {
  src_.deactivate();
  EXPECT_EQ(feed({data(force(0))}, 1 * kMs), Status::kNotActive);
}

TEST_F(ForceSourceLogic, ProcessAllocatesNothing) {
  std::vector<CanRxEntry> frames = {data(force(0)), data(heartbeat(0))};
  can::Frame bad = force(0);
  bad.data[3] ^= 0x10;
  frames.push_back(data(bad));
  frames.push_back(error_frame(CAN_ERR_BUSOFF));
  const long before = g_allocations.load();
  std::uint8_t c = 0;
  for (int i = 1; i <= 10000; ++i) {
    c = can::next_counter(c);
    frames[0] = data(force(c));
    frames[1] = data(heartbeat(c));
    (void)src_.process(frames, i * kMs, block_);
  }
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(ForceSourceFuzz, RandomFrameStreamsAreAllAccountedFor) {
  // Random mixtures of valid, corrupted and garbage frames on both IDs: no
  // crash, and every frame is either accepted or counted under one reason.
  std::mt19937 rng(2026);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> kind(0, 9);
  SocketCanForceSource src{SocketCanConfig{}};
  src.activate_without_socket(0);
  ForceBlock block;
  std::uint8_t fc = 0;
  std::uint8_t hc = 0;
  std::uint64_t total = 0;
  std::vector<CanRxEntry> frames;
  for (int cycle = 1; cycle <= 20000; ++cycle) {
    frames.clear();
    const int n = kind(rng) % 4;
    for (int i = 0; i < n; ++i) {
      can::Frame f;
      switch (kind(rng)) {
        case 0: case 1: case 2: case 3:
          f = force(fc);
          fc = can::next_counter(fc);
          break;
        case 4:
          f = heartbeat(hc);
          hc = can::next_counter(hc);
          break;
        case 5:  // one random bit flipped
          f = force(fc);
          f.data[static_cast<std::size_t>(byte(rng) % 8)] ^= static_cast<std::uint8_t>(1u << (byte(rng) % 8));
          break;
        case 6:  // truncated
          f = force(fc);
          f.dlc = static_cast<std::uint8_t>(byte(rng) % 8);
          break;
        default:  // garbage on one of the two IDs
          f.id = (byte(rng) & 1) ? 0x110 : 0x710;
          f.dlc = static_cast<std::uint8_t>(byte(rng) % 9);
          for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
          break;
      }
      frames.push_back(data(f));
    }
    total += frames.size();
    const Status st = src.process(frames, cycle * kMs, block);
    ASSERT_LE(block.count, kMaxForceSamplesPerBlock);
    if (st == Status::kOk) {
      ASSERT_EQ(block.fault_flags, 0u);
    }
  }
  const SocketCanStats& s = src.stats();
  EXPECT_EQ(s.frames_accepted + s.rejected_total() + s.node_not_ready + s.wrong_node + s.unexpected_id, total);
  EXPECT_GT(s.rejected[static_cast<std::size_t>(can::DecodeError::kCrc)], 0u);
  EXPECT_GT(s.rejected[static_cast<std::size_t>(can::DecodeError::kLayout)], 0u);
  EXPECT_GT(s.frames_accepted, total / 3);
}

// ------------------------------------------------------------- CNC side
class CncLogic : public ::testing::Test {
 protected:
  CncLogic() : cnc_(SocketCanConfig{}) { cnc_.activate_without_socket(0); }
  SocketCanCncInterface cnc_;
  CncState state_;
};

TEST_F(CncLogic, CommandsCarryIncrementingCountersAndHeartbeatEvery100ms) {
  can::Frame out[2];
  int heartbeats = 0;
  for (int i = 0; i < 300; ++i) {
    const std::size_t n = cnc_.build_frames(i * kMs, {87, false}, true, out);
    can::OverridePayload p;
    std::uint8_t c = 0;
    ASSERT_EQ(can::decode_override(out[0], p, c), can::DecodeError::kNone);
    EXPECT_EQ(out[0].id, 0x120u);
    EXPECT_EQ(c, i % 15);
    EXPECT_EQ(p.override_pct, 87);
    EXPECT_TRUE(p.control_active);
    if (n == 2) {
      can::HeartbeatPayload h;
      ASSERT_EQ(can::decode_heartbeat(out[1], h, c), can::DecodeError::kNone);
      EXPECT_EQ(out[1].id, 0x701u);
      EXPECT_EQ(h.node_id, 0x01);
      EXPECT_EQ(h.uptime_ms, static_cast<std::uint32_t>(i));
      ++heartbeats;
    }
  }
  EXPECT_EQ(heartbeats, 3);  // at 0, 100 and 200 ms
}

TEST_F(CncLogic, HandBackCarriesTheHoldOfTheLastCommandInControl) {
  can::Frame out[2];
  for (const bool hold : {true, false}) {
    (void)cnc_.build_frames(0, {0, hold}, true, out);
    (void)cnc_.build_hand_back_frames(kMs, out);
    can::OverridePayload p;
    std::uint8_t c = 0;
    ASSERT_EQ(can::decode_override(out[0], p, c), can::DecodeError::kNone);
    EXPECT_FALSE(p.control_active);
    EXPECT_EQ(p.feed_hold, hold) << "a hold we requested is latched through the hand-back";
    EXPECT_EQ(p.override_pct, 100);
  }
}

TEST_F(CncLogic, OverrideAbove254IsClampedOnTheWire) {
  can::Frame out[2];
  (void)cnc_.build_frames(0, {300, true}, true, out);
  can::OverridePayload p;
  std::uint8_t c = 0;
  ASSERT_EQ(can::decode_override(out[0], p, c), can::DecodeError::kNone);
  EXPECT_EQ(p.override_pct, 254);
  EXPECT_TRUE(p.feed_hold);
}

TEST_F(CncLogic, StatusFillsStateAndStaysFreshWithinTimeout) {
  can::StatusPayload sp{93, 1100, 1200, false, true, true};
  sp.tool_number = 12;
  const can::Frame st = can::encode_status(0x130, 0, sp);
  const can::Frame hb = can::encode_heartbeat(0x720, 0, {can::NodeState::kOperational, 0x20, 0});
  std::vector<CanRxEntry> frames = {data(st), data(hb)};
  EXPECT_EQ(cnc_.process(frames, 1 * kMs, state_), Status::kOk);
  EXPECT_EQ(state_.applied_override_pct, 93);
  EXPECT_EQ(state_.tool_number, 12);  // the tool table's key (docs/control.md)
  EXPECT_EQ(state_.actual_feed_mm_per_min, 1100.0);
  EXPECT_EQ(state_.programmed_feed_mm_per_min, 1200.0);
  EXPECT_TRUE(state_.cycle_running);
  EXPECT_FALSE(state_.feed_hold);
  EXPECT_TRUE(cnc_.control_accepted());
  EXPECT_EQ(cnc_.process({}, 21 * kMs, state_), Status::kOk);
  EXPECT_EQ(cnc_.process({}, 21 * kMs + 1, state_), Status::kStale);
  EXPECT_EQ(cnc_.last_fault_flags(), static_cast<std::uint32_t>(kSensorFaultStale));
  EXPECT_EQ(state_.applied_override_pct, 93);  // last known state kept
}

TEST_F(CncLogic, CorruptStatusIsRejected) {
  can::Frame st = can::encode_status(0x130, 0, {93, 1100, 1200, false, true, true});
  st.data[4] ^= 0x80;
  std::vector<CanRxEntry> frames = {data(st)};
  EXPECT_EQ(cnc_.process(frames, 1 * kMs, state_), Status::kFault);
  EXPECT_EQ(cnc_.last_fault_flags(), static_cast<std::uint32_t>(kSensorFaultCrc));
  EXPECT_EQ(state_.applied_override_pct, 100);  // untouched default
}

}  // namespace
}  // namespace cncfnn::hal
