#pragma once
// The tool table (docs/control.md): per tool (the CNC's T word) what differs
// from the config, in `<state directory>/tools.yaml` (the state directory,
// because teach-in writes it and the unit keeps /etc read-only):
//
//   tools:
//     - {number: 1, reference_n: 750}
//     - {number: 7, reference_n: 420, override_max_pct: 120, teeth: 3, model: model-t7.txt}
//
// Every key but `number` is optional; a missing one is the config's. FMIN and
// FMAX may only narrow the config's range (a tool never gets a feed the
// machine's config does not allow). `model` is a file name in the state
// directory: that tool's learned model (none: the config's `state.model_file`,
// shared by every tool without one).
// Read at start and on reload, written atomically after a teach-in. Service
// side only; a tool change reaches the loop as an operator request.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "control/operator_request.hpp"

namespace cncfnn::daemon {

struct ToolEntry {
  std::optional<double> reference_n;
  std::optional<double> override_min_pct;  ///< FMIN
  std::optional<double> override_max_pct;  ///< FMAX
  std::optional<int> teeth;
  std::optional<std::string> model;  ///< file name in the state directory
};

/// What an entry is checked against: the running config's.
struct ToolLimits {
  control::ReferenceRange reference;
  double override_min_pct = 0.0;
  double override_max_pct = 254.0;
};

/// The settings a tool runs with: its entry's, each missing one the config's.
struct ResolvedTool {
  control::ToolSettings settings;
  std::string model;  ///< file name in the state directory
};

class ToolTable {
 public:
  /// No file: an empty table. Throws config::ConfigError naming file, line,
  /// key, value and the allowed range for a bad one (a reference outside
  /// `limits.reference`, FMIN/FMAX outside the config's, FMIN above FMAX,
  /// teeth outside 1..64, a model that is not a plain file name).
  static ToolTable load(const std::filesystem::path& file, const ToolLimits& limits);

  [[nodiscard]] std::optional<ToolEntry> find(std::int32_t tool) const;
  void set_reference(std::int32_t tool, double reference_n) { tools_[tool].reference_n = reference_n; }
  /// Atomic (temporary file, fsync, rename); throws config::ModelFileError naming the file.
  void save(const std::filesystem::path& file) const;
  [[nodiscard]] std::size_t size() const noexcept { return tools_.size(); }

  [[nodiscard]] std::string to_yaml() const;

 private:
  std::map<std::int32_t, ToolEntry> tools_;
};

/// `entry` (none: a tool not in the table) over the config's `defaults`.
[[nodiscard]] ResolvedTool resolve_tool(const std::optional<ToolEntry>& entry, const ResolvedTool& defaults);

}  // namespace cncfnn::daemon
