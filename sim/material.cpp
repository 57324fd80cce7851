#include "sim/material.hpp"

#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "config/yaml_reader.hpp"

#ifndef CNCFNN_DATA_FROM_BIN
#error "CNCFNN_DATA_FROM_BIN must be defined by the build"
#endif

namespace cncfnn::sim {

std::vector<MaterialCoefficients> load_materials(const std::string& path) {
  config::YamlReader reader = config::YamlReader::from_file(path);
  config::ConfigNode root = reader.root();
  std::vector<MaterialCoefficients> out;
  for (config::ConfigNode& m : root.children("materials", 1, 64)) {
    MaterialCoefficients c;
    c.name = m.get<std::string>("name");
    c.ktc_n_per_mm2 = m.get<double>("ktc_n_per_mm2", 1.0, 20000.0);
    c.krc_n_per_mm2 = m.get<double>("krc_n_per_mm2", 0.0, 20000.0);
    c.kac_n_per_mm2 = m.get<double>("kac_n_per_mm2", -20000.0, 20000.0);
    c.kte_n_per_mm = m.get<double>("kte_n_per_mm", 0.0, 1000.0);
    c.kre_n_per_mm = m.get<double>("kre_n_per_mm", 0.0, 1000.0);
    c.kae_n_per_mm = m.get<double>("kae_n_per_mm", -1000.0, 1000.0);
    c.source = m.get<std::string>("source");
    for (const MaterialCoefficients& other : out) {
      if (other.name == c.name) m.fail("name", "material defined twice");
    }
    out.push_back(std::move(c));
  }
  reader.finish();
  return out;
}

const MaterialCoefficients& find_material(const std::vector<MaterialCoefficients>& materials,
                                          const std::string& name) {
  std::string names;
  for (const MaterialCoefficients& m : materials) {
    if (m.name == name) return m;
    names += names.empty() ? m.name : ", " + m.name;
  }
  throw std::out_of_range("unknown material '" + name + "' (known: " + names + ")");
}

std::string default_materials_path() {
  // Relative to the running executable, never an absolute path of the build
  // machine: /usr/bin/../share/cncfnn once installed, build/share/cncfnn in
  // the build tree (sim/CMakeLists.txt lays the copies out).
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path bin_dir = ec ? std::filesystem::current_path() : exe.parent_path();
  return (bin_dir / CNCFNN_DATA_FROM_BIN / "materials.yaml").lexically_normal().string();
}

}  // namespace cncfnn::sim
