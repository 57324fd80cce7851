#pragma once
// Milling cutter geometry.

#include <cstdint>

namespace cncfnn::sim {

enum class ToolType : std::uint8_t {
  kBallEnd = 0,  ///< hemispherical tip of radius D/2, cylindrical above it
  kFlatEnd = 1,  ///< cylindrical end mill (square end)
};

struct ToolGeometry {
  ToolType type = ToolType::kBallEnd;
  double diameter_mm = 20.0;
  int teeth = 2;
  double helix_deg = 30.0;  ///< helix angle at the cylindrical part
};

enum class MillingMode : std::uint8_t {
  kUp = 0,    ///< conventional: tooth enters at zero chip thickness
  kDown = 1,  ///< climb: tooth enters at full chip thickness
};

}  // namespace cncfnn::sim
