// Scenario loader on text in memory. Rejections are config::ConfigError only.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/config_error.hpp"
#include "sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cncfnn::sim::parse_scenario(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  } catch (const cncfnn::config::ConfigError&) {
    // expected: the loader's one error type
  }
  return 0;
}
