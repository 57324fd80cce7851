#pragma once
// Warm start and persistence of the learned model in the state directory.
// Service thread / start-up only.

#include <filesystem>
#include <optional>
#include <string>

#include "core/fnn_model.hpp"

namespace cncfnn::daemon {

struct WarmStartResult {
  std::optional<core::FnnModel> model;  ///< the persisted model, if present and valid
  std::string message;                  ///< what happened, for the log
  bool bad_file_kept_aside = false;
};

/// Loads `path` if it exists. An invalid file is renamed to
/// `<path>.bad-<unix time>` (kept for inspection) and the result is empty.
[[nodiscard]] WarmStartResult load_warm_start(const std::filesystem::path& path);

}  // namespace cncfnn::daemon
