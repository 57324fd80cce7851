#include "daemon/tool_table.hpp"

#include <spdlog/fmt/fmt.h>

#include <system_error>

#include "config/config_error.hpp"
#include "config/model_store.hpp"
#include "config/yaml_reader.hpp"

namespace cncfnn::daemon {

namespace {

template <class T>
std::optional<T> optional_number(config::ConfigNode& node, const char* key, T min, T max) {
  if (!node.has(key)) return std::nullopt;
  return node.get<T>(key, min, max);
}

// A model file stays in the state directory: the only place the unit may write.
bool plain_file_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name != "tools.yaml";
}

}  // namespace

ToolTable ToolTable::load(const std::filesystem::path& file, const ToolLimits& limits) {
  ToolTable t;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return t;
  config::YamlReader reader = config::YamlReader::from_file(file.string());
  config::ConfigNode root = reader.root();
  for (config::ConfigNode& tool : root.children("tools", 0, 10'000)) {
    const auto number = tool.get<std::int32_t>("number", 1, 99'999'999);
    ToolEntry e;
    if (tool.has("reference_n")) {
      e.reference_n = tool.get<double>(
          "reference_n", config::Range::open(limits.reference.above_n, limits.reference.below_n));
    }
    e.override_min_pct = optional_number(tool, "override_min_pct", limits.override_min_pct, limits.override_max_pct);
    e.override_max_pct = optional_number(tool, "override_max_pct", limits.override_min_pct, limits.override_max_pct);
    const double fmin = e.override_min_pct.value_or(limits.override_min_pct);
    const double fmax = e.override_max_pct.value_or(limits.override_max_pct);
    if (fmin > fmax) {
      tool.fail(e.override_min_pct ? "override_min_pct" : "override_max_pct",
                fmt::format("FMIN {} % must not exceed FMAX {} %", config::format_number(fmin),
                            config::format_number(fmax)));
    }
    e.teeth = optional_number(tool, "teeth", 1, control::kMaxToolTeeth);
    if (tool.has("model")) {
      e.model = tool.get<std::string>("model");
      if (!plain_file_name(*e.model)) tool.fail("model", "must be a file name in the state directory (no '/')");
    }
    if (t.tools_.count(number) != 0) tool.fail("number", "a second entry for this tool");
    t.tools_[number] = e;
  }
  reader.finish();
  return t;
}

std::optional<ToolEntry> ToolTable::find(std::int32_t tool) const {
  const auto it = tools_.find(tool);
  if (it == tools_.end()) return std::nullopt;
  return it->second;
}

std::string ToolTable::to_yaml() const {
  std::string s = "# cncfnn tool table: per tool (T word) what differs from the config (docs/control.md).\n"
                  "# cncfnnd rewrites this file after a teach-in.\ntools:\n";
  if (tools_.empty()) return s.substr(0, s.size() - 1) + " []\n";
  for (const auto& [number, e] : tools_) {
    s += fmt::format("  - {{number: {}", number);
    if (e.reference_n) s += fmt::format(", reference_n: {}", config::format_number(*e.reference_n));
    if (e.override_min_pct) s += fmt::format(", override_min_pct: {}", config::format_number(*e.override_min_pct));
    if (e.override_max_pct) s += fmt::format(", override_max_pct: {}", config::format_number(*e.override_max_pct));
    if (e.teeth) s += fmt::format(", teeth: {}", *e.teeth);
    if (e.model) s += fmt::format(", model: \"{}\"", *e.model);
    s += "}\n";
  }
  return s;
}

void ToolTable::save(const std::filesystem::path& file) const { config::save_text_atomic(file, to_yaml(), "tool table"); }

ResolvedTool resolve_tool(const std::optional<ToolEntry>& entry, const ResolvedTool& defaults) {
  if (!entry) return defaults;
  ResolvedTool r = defaults;
  r.settings.reference_n = entry->reference_n.value_or(defaults.settings.reference_n);
  r.settings.override_min_pct = entry->override_min_pct.value_or(defaults.settings.override_min_pct);
  r.settings.override_max_pct = entry->override_max_pct.value_or(defaults.settings.override_max_pct);
  r.settings.teeth = entry->teeth.value_or(defaults.settings.teeth);
  r.model = entry->model.value_or(defaults.model);
  return r;
}

}  // namespace cncfnn::daemon
