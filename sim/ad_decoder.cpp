#include "sim/ad_decoder.hpp"

namespace cncfnn::sim {

std::size_t decode_ad_block(std::span<const std::uint16_t> words, const AdDecoderConfig& config,
                            std::span<DecodedForce> out, std::uint32_t& flags) noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < words.size() && n < out.size(); i += 3) {
    const AdSample x = decode_ad_word(words[i]);
    const AdSample y = decode_ad_word(words[i + 1]);
    const AdSample z = decode_ad_word(words[i + 2]);
    if (x.channel != config.channel_x || y.channel != config.channel_y || z.channel != config.channel_z) {
      flags |= kAdDecodeFlagWrongChannel;
      continue;
    }
    if (ad_at_rail(x.code) || ad_at_rail(y.code) || ad_at_rail(z.code)) flags |= kAdDecodeFlagRail;
    out[n].fx_n = ad_volts(x.code, config.range) * config.scale_x_n_per_v;
    out[n].fy_n = ad_volts(y.code, config.range) * config.scale_y_n_per_v;
    out[n].fz_n = ad_volts(z.code, config.range) * config.scale_z_n_per_v;
    ++n;
  }
  return n;
}

}  // namespace cncfnn::sim
