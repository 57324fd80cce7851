#pragma once
// Workpiece materials as data: mechanistic (Altintas) cutting coefficients
// read from materials.yaml (sim/data/ in the source tree, installed to
// <prefix>/share/cncfnn/), each set with its source.

#include <string>
#include <vector>

namespace cncfnn::sim {

/// Linear edge-force model coefficients: dF = Kc h db + Ke db per direction.
struct MaterialCoefficients {
  std::string name;
  double ktc_n_per_mm2 = 0.0;  ///< tangential cutting (shearing) coefficient
  double krc_n_per_mm2 = 0.0;  ///< radial cutting coefficient
  double kac_n_per_mm2 = 0.0;  ///< axial cutting coefficient
  double kte_n_per_mm = 0.0;   ///< tangential edge (ploughing) coefficient
  double kre_n_per_mm = 0.0;   ///< radial edge coefficient
  double kae_n_per_mm = 0.0;   ///< axial edge coefficient
  std::string source;          ///< where the set comes from
};

/// Reads every material of a materials file through the strict reader;
/// throws config::ConfigError naming file, line, key, value and range.
[[nodiscard]] std::vector<MaterialCoefficients> load_materials(const std::string& path);

/// The named material of `materials`; throws std::out_of_range listing the names.
[[nodiscard]] const MaterialCoefficients& find_material(const std::vector<MaterialCoefficients>& materials,
                                                        const std::string& name);

/// Path of the materials file: <directory of the running executable>/
/// CNCFNN_DATA_FROM_BIN/materials.yaml, i.e. <prefix>/share/cncfnn when
/// installed; the build tree holds copies at the same relative place.
[[nodiscard]] std::string default_materials_path();

}  // namespace cncfnn::sim
