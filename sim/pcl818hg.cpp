#include "sim/pcl818hg.hpp"

#include <cmath>

namespace cncfnn::sim {

std::uint16_t ad_code(double v, const AdRange& range) noexcept {
  if (std::isnan(v)) return 0;
  const double c = std::floor((v - range.min_v) / range.lsb_v());
  if (c <= 0.0) return 0;
  if (c >= static_cast<double>(kAdMaxCode)) return kAdMaxCode;
  return static_cast<std::uint16_t>(c);
}

}  // namespace cncfnn::sim
