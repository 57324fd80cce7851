// Scenario loader on text in memory. Rejections are config::ConfigError only.
// The materials table is read once, not for every input (docs/testing.md has
// the executions per second before and after).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "config/config_error.hpp"
#include "sim/material.hpp"
#include "sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<cncfnn::sim::MaterialCoefficients> materials =
      cncfnn::sim::load_materials(cncfnn::sim::default_materials_path());
  try {
    (void)cncfnn::sim::parse_scenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml",
                                      materials);
  } catch (const cncfnn::config::ConfigError&) {
    // expected: the loader's one error type
  }
  return 0;
}
