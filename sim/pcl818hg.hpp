#pragma once
// Advantech PCL-818HG data-acquisition card, A/D part: 12-bit successive
// approximation converter, 100 kS/s, programmable-gain input.
//
// Data word (what a driver reads as one 16-bit sample: the A/D high byte at
// base+1 in bits 15..8, the low byte at base+0 in bits 7..0):
//
//   bit  15 ........ 4   3 .. 0
//        [ AD11 .. AD0 ] [ CH3 .. CH0 ]
//
//   code    = word >> 4       (0 .. 4095, offset binary: 0 = range minimum)
//   channel = word & 0x0F     (the multiplexer channel this conversion came from)
//
// This is the layout the Linux comedi pcl818 driver decodes
// (val = inb(base+1) << 8 | inb(base+0); chan = val & 0xf; code = val >> 4).
//
// Input range ("range code" written to the range register, base+1), as in
// comedi's range_pcl818hg_ai table:
//   0: +-5 V     1: +-0.5 V   2: +-0.05 V   3: +-0.005 V
//   4: 0..10 V   5: 0..1 V    6: 0..0.1 V   7: 0..0.01 V
//   8: +-10 V    9: +-1 V    10: +-0.1 V   11: +-0.01 V
//
// Quantiser: LSB = (max - min) / 4096; code = floor((v - min) / LSB),
// clamped to 0 .. 4095 (saturation at the rails). Decoding back:
// v = min + (code + 0.5) LSB (centre of the code's interval; comedi's
// code * (max - min) / 4095 differs by less than one LSB).

#include <array>
#include <cstdint>

namespace cncfnn::sim {

inline constexpr int kAdBits = 12;
inline constexpr std::uint16_t kAdMaxCode = 4095;
inline constexpr int kAdRangeCount = 12;

/// One input range of the PGA.
struct AdRange {
  double min_v = 0.0;
  double max_v = 0.0;
  [[nodiscard]] constexpr double lsb_v() const noexcept { return (max_v - min_v) / 4096.0; }
};

/// The twelve PCL-818HG ranges indexed by range code.
inline constexpr std::array<AdRange, kAdRangeCount> kPcl818hgRanges{{
    {-5.0, 5.0}, {-0.5, 0.5}, {-0.05, 0.05}, {-0.005, 0.005},
    {0.0, 10.0}, {0.0, 1.0}, {0.0, 0.1}, {0.0, 0.01},
    {-10.0, 10.0}, {-1.0, 1.0}, {-0.1, 0.1}, {-0.01, 0.01},
}};

/// A decoded data word.
struct AdSample {
  std::uint8_t channel = 0;
  std::uint16_t code = 0;
};

/// Code of voltage v in `range` (floor quantiser, saturating). NaN gives 0.
[[nodiscard]] std::uint16_t ad_code(double v, const AdRange& range) noexcept;
/// The 16-bit data word of a conversion.
[[nodiscard]] constexpr std::uint16_t ad_word(std::uint8_t channel, std::uint16_t code) noexcept {
  return static_cast<std::uint16_t>(((code & kAdMaxCode) << 4) | (channel & 0x0F));
}
/// Split a data word into channel and code.
[[nodiscard]] constexpr AdSample decode_ad_word(std::uint16_t word) noexcept {
  return {static_cast<std::uint8_t>(word & 0x0F), static_cast<std::uint16_t>(word >> 4)};
}
/// Voltage at the centre of a code's interval.
[[nodiscard]] constexpr double ad_volts(std::uint16_t code, const AdRange& range) noexcept {
  return range.min_v + (static_cast<double>(code) + 0.5) * range.lsb_v();
}
/// True for a code at either rail (input saturated or beyond).
[[nodiscard]] constexpr bool ad_at_rail(std::uint16_t code) noexcept { return code == 0 || code == kAdMaxCode; }

}  // namespace cncfnn::sim
