// Strict YAML reader: any text, then a fixed schema of getters of every kind
// (numbers, bools, strings, names, lists, nested and sequenced mappings) and
// finish(). Rejections are config::ConfigError only.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/config_error.hpp"
#include "config/yaml_reader.hpp"

using cncfnn::config::ConfigError;
using cncfnn::config::ConfigNode;
using cncfnn::config::Range;
using cncfnn::config::YamlReader;

namespace {

void read_schema(ConfigNode node, int depth) {
  (void)node.get<double>("number", Range::open_closed(0.0, 1e6), 1.0);
  (void)node.get<int>("count", 1, 100);
  (void)node.get_or<std::uint64_t>("big", 7, 0, 1'000'000'000'000);
  (void)node.get_bool_or("flag", false);
  if (node.has("name")) (void)node.get<std::string>("name");
  (void)node.get_choice("kind", {"pi", "fnn", "fuzzy", "constant"});
  (void)node.get_choices("membership", {"gaussian", "fnn5"}, 2, "inputs e, ec");
  (void)node.get_doubles("values", -10.0, 10.0, 1, 8);
  if (node.get<double>("limit", Range::closed(-1.0, 1.0)) > 0.5) node.fail("limit", "must be <= 0.5 here");
  if (depth >= 2) return;
  if (node.has("child")) read_schema(node.child("child"), depth + 1);
  if (node.has("items")) {
    for (ConfigNode item : node.children("items", 0, 16)) read_schema(item, depth + 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    YamlReader reader = YamlReader::from_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    read_schema(reader.root(), 0);
    reader.finish();
  } catch (const ConfigError&) {
    // expected: the reader's one error type
  }
  return 0;
}
