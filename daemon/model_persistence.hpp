#pragma once
// Warm start and persistence of the learned model in the state directory.
// Service thread / start-up only.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/fnn_model.hpp"
#include "core/fnn_shape.hpp"

namespace cncfnn::daemon {

struct WarmStartResult {
  std::optional<core::FnnModel> model;  ///< the persisted model, if present, valid and of the expected shape
  std::string message;                  ///< what happened, for the log
  bool rejected = false;                ///< a file was there but not taken (kept aside if it could be)
  bool bad_file_kept_aside = false;
  std::filesystem::path kept_aside_as;  ///< where, if kept aside
  std::vector<std::filesystem::path> stale_temp_files_removed;
};

/// Removes the temporary files of saves that were killed (see
/// config::remove_stale_temp_files), then loads `path` if it exists. A file
/// that is invalid, or valid but of another shape than `expected_shape`, is
/// never overwritten by the next save: it is kept aside (keep_aside) and the
/// result is empty.
[[nodiscard]] WarmStartResult load_warm_start(const std::filesystem::path& path,
                                              const core::FnnShape& expected_shape);

struct KeptAside {
  bool moved = false;
  std::filesystem::path to;  ///< where the file went, if moved
  std::string message;       ///< "kept aside as ..." or "could not move it aside: ..."
};

/// Renames `path` to `<path>.bad-<unix second>`, or `...-2`, `...-3` ... when
/// that name is taken: never replaces an existing file (renameat2
/// RENAME_NOREPLACE, or link() + unlink() where the filesystem lacks it).
[[nodiscard]] KeptAside keep_aside(const std::filesystem::path& path);

}  // namespace cncfnn::daemon
