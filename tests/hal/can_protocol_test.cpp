// Golden byte vectors for every frame type of docs/can-protocol.md, the CRC
// against published check values, and the rolling-counter rules.
//
// The golden frames were computed by an independent bit-serial CRC written in
// Python (not this code), which itself reproduces the AUTOSAR CRC library's
// published CRC-8 SAE J1850 table below.

#include "hal/can_protocol.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace cncfnn::hal::can {
namespace {

using Bytes = std::array<std::uint8_t, 8>;

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

TEST(CanCrc, SaeJ1850MatchesCatalogueCheckValue) {
  EXPECT_EQ(crc8_sae_j1850(bytes_of("123456789")), 0x4B);
}

TEST(CanCrc, ZeroInitVariantMatchesCatalogueCheckValue) {
  // CRC-8 poly 0x1D, init 0, no XOR (catalogue name CRC-8/GSM-A): check 0x37.
  const auto b = bytes_of("123456789");
  EXPECT_EQ(crc8_j1850_update(0x00, b), 0x37);
}

TEST(CanCrc, SaeJ1850MatchesAutosarCrcLibraryTable) {
  struct Case {
    std::vector<std::uint8_t> data;
    std::uint8_t crc;
  };
  const std::vector<Case> cases = {
      {{0x00, 0x00, 0x00, 0x00}, 0x59},
      {{0xF2, 0x01, 0x83}, 0x37},
      {{0x0F, 0xAA, 0x00, 0x55}, 0x79},
      {{0x00, 0xFF, 0x55, 0x11}, 0xB8},
      {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0xCB},
      {{0x92, 0x6B, 0x55}, 0x8C},
      {{0xFF, 0xFF, 0xFF, 0xFF}, 0x74},
  };
  for (const auto& c : cases) EXPECT_EQ(crc8_sae_j1850(c.data), c.crc);
}

void expect_bytes(const Frame& f, std::uint32_t id, const Bytes& want) {
  EXPECT_EQ(f.id, id);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_FALSE(f.extended);
  EXPECT_FALSE(f.remote);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(f.data[i], want[i]) << "byte " << i;
}

Frame frame_of(std::uint32_t id, const Bytes& b) {
  Frame f;
  f.id = id;
  f.dlc = 8;
  f.data = b;
  return f;
}

// ------------------------------------------------------------------- force
const Bytes kForceGolden = {0xAA, 0x03, 0xDC, 0x05, 0x0F, 0xFF, 0x1F, 0x4E};
const Bytes kForceFlagsGolden = {0xEE, 0x3E, 0xF0, 0xD8, 0x10, 0x27, 0xF0, 0xD8};

TEST(CanForceFrame, EncodesGoldenBytes) {
  expect_bytes(encode_force(0x110, 3, {750.0, -120.5, 9999.5, false, false}), 0x110, kForceGolden);
  expect_bytes(encode_force(0x110, 14, {-5000.0, 5000.0, -5000.0, true, true}), 0x110, kForceFlagsGolden);
}

TEST(CanForceFrame, DecodesGoldenBytes) {
  ForcePayload p;
  std::uint8_t counter = 99;
  ASSERT_EQ(decode_force(frame_of(0x110, kForceGolden), p, counter), DecodeError::kNone);
  EXPECT_EQ(counter, 3);
  EXPECT_EQ(p.fx_n, 750.0);
  EXPECT_EQ(p.fy_n, -120.5);
  EXPECT_EQ(p.fz_n, 9999.5);
  EXPECT_FALSE(p.amplifier_overload);
  EXPECT_FALSE(p.amplifier_reset);
  ASSERT_EQ(decode_force(frame_of(0x110, kForceFlagsGolden), p, counter), DecodeError::kNone);
  EXPECT_EQ(counter, 14);
  EXPECT_EQ(p.fx_n, -5000.0);
  EXPECT_TRUE(p.amplifier_overload);
  EXPECT_TRUE(p.amplifier_reset);
}

TEST(CanForceFrame, RoundsToHalfNewtonAndSaturatesRawField) {
  ForcePayload p{100.26, 1e9, -1e9, false, false};
  const Frame f = encode_force(0x110, 0, p);
  EXPECT_EQ(static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8)), 201);    // 100.5 N
  EXPECT_EQ(static_cast<std::int16_t>(f.data[4] | (f.data[5] << 8)), 32767);  // saturated
  EXPECT_EQ(static_cast<std::int16_t>(f.data[6] | (f.data[7] << 8)), -32767);  // not the NA code
}

TEST(CanForceFrame, RejectsOutOfRangeAndNotAvailable) {
  ForcePayload out;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {5000.5, 0, 0, false, false}), out, c), DecodeError::kRange);
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {0, -5000.5, 0, false, false}), out, c), DecodeError::kRange);
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {0, 0, 10000.5, false, false}), out, c), DecodeError::kRange);
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {0, 0, -5000.5, false, false}), out, c), DecodeError::kRange);
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {NAN, 0, 0, false, false}), out, c), DecodeError::kRange);
  EXPECT_EQ(decode_force(encode_force(0x110, 0, {0, 0, 10000.0, false, false}), out, c), DecodeError::kNone);
}

TEST(CanForceFrame, RejectsReservedFlagBits) {
  Frame f = encode_force(0x110, 1, {});
  f.data[1] |= 0x40;
  reseal(f, kDataIdForce);
  ForcePayload out;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_force(f, out, c), DecodeError::kReserved);
}

// ---------------------------------------------------------------- override
const Bytes kOverrideGolden = {0x7B, 0x20, 0x57, 0x00, 0x00, 0x00, 0x00, 0x00};
const Bytes kOverrideHoldGolden = {0x89, 0x39, 0xFE, 0x00, 0x00, 0x00, 0x00, 0x00};

TEST(CanOverrideFrame, EncodesGoldenBytes) {
  expect_bytes(encode_override(0x120, 0, {87, false, true}), 0x120, kOverrideGolden);
  expect_bytes(encode_override(0x120, 9, {254, true, true}), 0x120, kOverrideHoldGolden);
}

TEST(CanOverrideFrame, DecodesGoldenBytes) {
  OverridePayload p;
  std::uint8_t c = 99;
  ASSERT_EQ(decode_override(frame_of(0x120, kOverrideHoldGolden), p, c), DecodeError::kNone);
  EXPECT_EQ(c, 9);
  EXPECT_EQ(p.override_pct, 254);
  EXPECT_TRUE(p.feed_hold);
  EXPECT_TRUE(p.control_active);
}

TEST(CanOverrideFrame, Rejects255PercentAndNonZeroReservedBytes) {
  OverridePayload p;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_override(encode_override(0x120, 0, {255, false, true}), p, c), DecodeError::kRange);
  Frame f = encode_override(0x120, 0, {100, false, true});
  f.data[7] = 1;
  reseal(f, kDataIdOverride);
  EXPECT_EQ(decode_override(f, p, c), DecodeError::kReserved);
}

// ------------------------------------------------------------------ status
const Bytes kStatusGolden = {0x2E, 0x67, 0x57, 0xD2, 0x04, 0xDC, 0x05, 0x00};

TEST(CanStatusFrame, EncodesGoldenBytes) {
  expect_bytes(encode_status(0x130, 7, {87, 1234, 1500, false, true, true}), 0x130, kStatusGolden);
}

TEST(CanStatusFrame, DecodesGoldenBytes) {
  StatusPayload p;
  std::uint8_t c = 99;
  ASSERT_EQ(decode_status(frame_of(0x130, kStatusGolden), p, c), DecodeError::kNone);
  EXPECT_EQ(c, 7);
  EXPECT_EQ(p.applied_override_pct, 87);
  EXPECT_EQ(p.actual_feed_mm_per_min, 1234);
  EXPECT_EQ(p.programmed_feed_mm_per_min, 1500);
  EXPECT_FALSE(p.feed_hold);
  EXPECT_TRUE(p.cycle_running);
  EXPECT_TRUE(p.control_accepted);
}

TEST(CanStatusFrame, CarriesTheToolNumberInByte7AndZeroIsNotReported) {
  StatusPayload p;
  std::uint8_t c = 0;
  StatusPayload sent{87, 1234, 1500, false, true, true};
  sent.tool_number = 7;
  const Frame f = encode_status(0x130, 7, sent);
  EXPECT_EQ(f.data[7], 7);
  ASSERT_EQ(decode_status(f, p, c), DecodeError::kNone);
  EXPECT_EQ(p.tool_number, 7);
  ASSERT_EQ(decode_status(frame_of(0x130, kStatusGolden), p, c), DecodeError::kNone);  // byte 7 = 0
  EXPECT_EQ(p.tool_number, 0);
}

TEST(CanStatusFrame, RejectsFeedAbove60000AndOverrideAbove254) {
  StatusPayload p;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_status(encode_status(0x130, 0, {100, 60001, 0, false, false, false}), p, c),
            DecodeError::kRange);
  EXPECT_EQ(decode_status(encode_status(0x130, 0, {100, 0, 60001, false, false, false}), p, c),
            DecodeError::kRange);
  EXPECT_EQ(decode_status(encode_status(0x130, 0, {255, 0, 0, false, false, false}), p, c),
            DecodeError::kRange);
  EXPECT_EQ(decode_status(encode_status(0x130, 0, {254, 60000, 60000, false, false, false}), p, c),
            DecodeError::kNone);
}

// --------------------------------------------------------------- heartbeat
const Bytes kHeartbeatGolden = {0x64, 0x05, 0x01, 0x10, 0x78, 0x56, 0x34, 0x12};

TEST(CanHeartbeatFrame, EncodesGoldenBytes) {
  expect_bytes(encode_heartbeat(0x710, 5, {NodeState::kOperational, 0x10, 0x12345678}), 0x710,
               kHeartbeatGolden);
}

TEST(CanHeartbeatFrame, DecodesGoldenBytes) {
  HeartbeatPayload p;
  std::uint8_t c = 99;
  ASSERT_EQ(decode_heartbeat(frame_of(0x710, kHeartbeatGolden), p, c), DecodeError::kNone);
  EXPECT_EQ(c, 5);
  EXPECT_EQ(p.state, NodeState::kOperational);
  EXPECT_EQ(p.node_id, 0x10);
  EXPECT_EQ(p.uptime_ms, 0x12345678u);
}

TEST(CanHeartbeatFrame, RejectsUnknownNodeState) {
  Frame f = encode_heartbeat(0x710, 0, {});
  f.data[2] = 3;
  reseal(f, kDataIdHeartbeat);
  HeartbeatPayload p;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_heartbeat(f, p, c), DecodeError::kReserved);
}

// ------------------------------------------------------------ envelope
TEST(CanEnvelope, CounterFifteenIsRejectedEvenWithValidCrc) {
  Frame f = encode_force(0x110, 0, {});
  f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0) | 0x0F);
  reseal(f, kDataIdForce);
  ForcePayload p;
  std::uint8_t c = 0;
  EXPECT_EQ(decode_force(f, p, c), DecodeError::kCounter);
}

TEST(CanEnvelope, EncoderTakesCounterModulo15) {
  EXPECT_EQ(encode_force(0x110, 15, {}).data[1] & 0x0F, 0);
  EXPECT_EQ(encode_force(0x110, 17, {}).data[1] & 0x0F, 2);
}

TEST(CanEnvelope, ExtendedAndRemoteFramesAreRejected) {
  Frame f = frame_of(0x110, kForceGolden);
  ForcePayload p;
  std::uint8_t c = 0;
  f.extended = true;
  EXPECT_EQ(decode_force(f, p, c), DecodeError::kLayout);
  f.extended = false;
  f.remote = true;
  EXPECT_EQ(decode_force(f, p, c), DecodeError::kLayout);
}

TEST(CanEnvelope, FrameOfOneTypeFailsCrcAsAnyOtherType) {
  // The Data ID enters the CRC: a frame can't masquerade as another type.
  const Frame frames[] = {frame_of(0, kForceGolden), frame_of(0, kOverrideGolden),
                          frame_of(0, kStatusGolden), frame_of(0, kHeartbeatGolden)};
  for (int i = 0; i < 4; ++i) {
    ForcePayload fp;
    OverridePayload op;
    StatusPayload sp;
    HeartbeatPayload hp;
    std::uint8_t c = 0;
    const DecodeError e[] = {decode_force(frames[i], fp, c), decode_override(frames[i], op, c),
                             decode_status(frames[i], sp, c), decode_heartbeat(frames[i], hp, c)};
    for (int j = 0; j < 4; ++j) {
      EXPECT_EQ(e[j], i == j ? DecodeError::kNone : DecodeError::kCrc) << i << " as " << j;
    }
  }
}

TEST(CanEnvelope, DecodeErrorNamesAreDistinct) {
  EXPECT_STREQ(to_string(DecodeError::kCrc), "crc");
  EXPECT_STREQ(to_string(DecodeError::kRange), "range");
  EXPECT_STREQ(to_string(DecodeError::kLayout), "layout");
}

// ---------------------------------------------------------------- counter
TEST(CanCounterCheck, AcceptsConsecutiveAcrossTheWrap) {
  CounterCheck cc(2);
  EXPECT_EQ(cc.check(13), CounterVerdict::kInitial);
  EXPECT_EQ(cc.check(14), CounterVerdict::kOk);
  EXPECT_EQ(cc.check(0), CounterVerdict::kOk);
  EXPECT_EQ(cc.check(1), CounterVerdict::kOk);
}

TEST(CanCounterCheck, ToleratesLossUpToMaxDeltaAndCountsIt) {
  CounterCheck cc(3);
  (void)cc.check(14);
  EXPECT_EQ(cc.check(2), CounterVerdict::kOkLost);  // 0 and 1 lost
  EXPECT_EQ(cc.last_lost(), 2);
  EXPECT_EQ(cc.check(3), CounterVerdict::kOk);
  EXPECT_EQ(cc.last_lost(), 0);
}

TEST(CanCounterCheck, FrozenCounterIsRepeatedEveryTime) {
  CounterCheck cc(2);
  (void)cc.check(4);
  EXPECT_EQ(cc.check(4), CounterVerdict::kRepeated);
  EXPECT_EQ(cc.check(4), CounterVerdict::kRepeated);
  EXPECT_EQ(cc.check(5), CounterVerdict::kOk);
}

TEST(CanCounterCheck, JumpRejectsThenResynchronises) {
  CounterCheck cc(2);
  (void)cc.check(0);
  EXPECT_EQ(cc.check(5), CounterVerdict::kJumped);
  EXPECT_EQ(cc.check(6), CounterVerdict::kOk);
}

TEST(CanCounterCheck, ResetMakesNextFrameInitial) {
  CounterCheck cc(1);
  (void)cc.check(0);
  cc.reset();
  EXPECT_EQ(cc.check(9), CounterVerdict::kInitial);
}

TEST(CanCounterCheck, NextCounterWrapsAfter14) {
  EXPECT_EQ(next_counter(13), 14);
  EXPECT_EQ(next_counter(14), 0);
}

}  // namespace
}  // namespace cncfnn::hal::can
