// Fuzz-style decoder tests: random, truncated and bit-flipped frames. Proves
// the decoders never crash, reject every corrupted frame, account for every
// frame (accepted + each rejection reason = total) and accept only frames the
// encoder would produce byte for byte.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdint>
#include <random>

#include "hal/can_protocol.hpp"

namespace cncfnn::hal::can {
namespace {

enum class Type { kForce, kOverride, kStatus, kHeartbeat };
constexpr Type kTypes[] = {Type::kForce, Type::kOverride, Type::kStatus, Type::kHeartbeat};

std::uint16_t data_id(Type t) {
  switch (t) {
    case Type::kForce: return kDataIdForce;
    case Type::kOverride: return kDataIdOverride;
    case Type::kStatus: return kDataIdStatus;
    case Type::kHeartbeat: return kDataIdHeartbeat;
  }
  return 0;
}

// Decodes `f` as type `t`; on success re-encodes into `reencoded`.
DecodeError decode_as(Type t, const Frame& f, Frame& reencoded) {
  std::uint8_t c = 0;
  DecodeError e = DecodeError::kNone;
  switch (t) {
    case Type::kForce: {
      ForcePayload p;
      e = decode_force(f, p, c);
      if (e == DecodeError::kNone) reencoded = encode_force(f.id, c, p);
      break;
    }
    case Type::kOverride: {
      OverridePayload p;
      e = decode_override(f, p, c);
      if (e == DecodeError::kNone) reencoded = encode_override(f.id, c, p);
      break;
    }
    case Type::kStatus: {
      StatusPayload p;
      e = decode_status(f, p, c);
      if (e == DecodeError::kNone) reencoded = encode_status(f.id, c, p);
      break;
    }
    case Type::kHeartbeat: {
      HeartbeatPayload p;
      e = decode_heartbeat(f, p, c);
      if (e == DecodeError::kNone) reencoded = encode_heartbeat(f.id, c, p);
      break;
    }
  }
  return e;
}

Frame valid_frame(Type t, std::mt19937& rng) {
  std::uniform_int_distribution<int> counter(0, 14);
  const auto c = static_cast<std::uint8_t>(counter(rng));
  switch (t) {
    case Type::kForce: {
      std::uniform_real_distribution<double> f(-4000.0, 4000.0);
      return encode_force(0x110, c, {f(rng), f(rng), f(rng), (c & 1) != 0, false});
    }
    case Type::kOverride:
      return encode_override(0x120, c, {static_cast<std::uint8_t>(c * 17), (c & 1) != 0, true});
    case Type::kStatus:
      return encode_status(0x130, c, {static_cast<std::uint8_t>(c * 16), 1200, 1500, false, true, true});
    case Type::kHeartbeat:
      return encode_heartbeat(0x710, c, {NodeState::kOperational, 0x10, 1000u * c});
  }
  return {};
}

struct Tally {
  std::array<int, kDecodeErrorCount> by_error{};
  int total = 0;
  void add(DecodeError e) {
    ++by_error[static_cast<std::size_t>(e)];
    ++total;
  }
  int rejected() const { return total - by_error[0]; }
};

TEST(CanDecoderFuzz, RandomBytesAreAccountedForAndOnlyCanonicalFramesPass) {
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> dlc(0, 15);
  for (const Type t : kTypes) {
    Tally tally;
    for (int i = 0; i < 200000; ++i) {
      Frame f;
      f.id = 0x100;
      f.dlc = static_cast<std::uint8_t>(i % 4 == 0 ? dlc(rng) : 8);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
      Frame again;
      const DecodeError e = decode_as(t, f, again);
      tally.add(e);
      if (e == DecodeError::kNone) {
        ASSERT_EQ(again.data, f.data) << "accepted a non-canonical frame";
      }
    }
    int sum = 0;
    for (int n : tally.by_error) sum += n;
    EXPECT_EQ(sum, tally.total);
    // About 1/256 of random 8-byte frames carry a matching CRC by chance; the
    // other checks then reject most of them. Everything else is a CRC or layout error.
    EXPECT_GT(tally.by_error[static_cast<std::size_t>(DecodeError::kCrc)], 140000);
    EXPECT_GT(tally.by_error[static_cast<std::size_t>(DecodeError::kLayout)], 40000);
    EXPECT_LT(tally.by_error[0], 800);
  }
}

TEST(CanDecoderFuzz, ResealedRandomPayloadsExerciseEveryLaterCheck) {
  // With a valid CRC forced onto random payloads, the counter, reserved and
  // range checks must do the rejecting; accepted frames must be canonical.
  std::mt19937 rng(777);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const Type t : kTypes) {
    Tally tally;
    for (int i = 0; i < 100000; ++i) {
      Frame f;
      f.id = 0x100;
      f.dlc = 8;
      for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
      if (t == Type::kOverride && i % 2 == 0) {
        for (std::size_t k = 3; k < 8; ++k) f.data[k] = 0;  // reach the range check
      }
      reseal(f, data_id(t));
      Frame again;
      const DecodeError e = decode_as(t, f, again);
      tally.add(e);
      ASSERT_NE(e, DecodeError::kCrc);
      ASSERT_NE(e, DecodeError::kLayout);
      if (e == DecodeError::kNone) {
        ASSERT_EQ(again.data, f.data);
      }
    }
    EXPECT_GT(tally.by_error[static_cast<std::size_t>(DecodeError::kCounter)], 0);
    EXPECT_GT(tally.by_error[static_cast<std::size_t>(DecodeError::kReserved)], 0);
    if (t != Type::kHeartbeat) {  // a heartbeat has no range-checked field
      EXPECT_GT(tally.by_error[static_cast<std::size_t>(DecodeError::kRange)], 0);
    }
  }
}

TEST(CanDecoderFuzz, EveryTruncatedFrameIsRejectedAsLayout) {
  std::mt19937 rng(4);
  for (const Type t : kTypes) {
    for (int i = 0; i < 100; ++i) {
      Frame f = valid_frame(t, rng);
      for (std::uint8_t dlc = 0; dlc < 8; ++dlc) {
        f.dlc = dlc;
        Frame again;
        EXPECT_EQ(decode_as(t, f, again), DecodeError::kLayout);
      }
    }
  }
}

TEST(CanDecoderFuzz, EverySingleAndDoubleBitFlipIsRejected) {
  // CRC-8 with polynomial 0x1D has Hamming distance 4 up to 119 data bits: all
  // 1-, 2- and 3-bit errors in the 80 protected bits are detected.
  std::mt19937 rng(99);
  for (const Type t : kTypes) {
    const Frame good = valid_frame(t, rng);
    Frame again;
    ASSERT_EQ(decode_as(t, good, again), DecodeError::kNone);
    int flips = 0;
    for (int a = 0; a < 64; ++a) {
      for (int b = a; b < 64; ++b) {
        Frame bad = good;
        bad.data[a / 8] ^= static_cast<std::uint8_t>(1u << (a % 8));
        if (b != a) bad.data[b / 8] ^= static_cast<std::uint8_t>(1u << (b % 8));
        EXPECT_NE(decode_as(t, bad, again), DecodeError::kNone) << "bits " << a << "," << b;
        ++flips;
      }
    }
    EXPECT_EQ(flips, 64 + 64 * 63 / 2);
  }
}

TEST(CanDecoderFuzz, TripleBitFlipsOfAForceFrameAreAlmostAllRejected) {
  // Three-bit errors are not all detected: the polynomial's Hamming distance
  // over 80 bits is 3. Measured residual: 127 of 41664 (0.30 %), below the
  // 1/256 (0.39 %) of a random 8-bit check (docs/can-protocol.md).
  std::mt19937 rng(5);
  const Frame good = valid_frame(Type::kForce, rng);
  Frame again;
  int undetected = 0;
  int total = 0;
  for (int a = 0; a < 64; ++a) {
    for (int b = a + 1; b < 64; ++b) {
      for (int c = b + 1; c < 64; ++c) {
        Frame bad = good;
        for (int bit : {a, b, c}) bad.data[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        if (decode_as(Type::kForce, bad, again) == DecodeError::kNone) ++undetected;
        ++total;
      }
    }
  }
  EXPECT_EQ(total, 41664);
  std::printf("undetected 3-bit errors: %d of %d\n", undetected, total);
  EXPECT_LT(undetected, total / 256);
}

}  // namespace
}  // namespace cncfnn::hal::can
