#pragma once
// Saving and loading a learned model file (format: core/fnn_model_text.hpp).
// Saving is atomic: the text goes to a temporary file in the same directory,
// is fsync'ed, renamed over the target and the directory is fsync'ed, so a
// crash or kill -9 at any point leaves either the old or the new file whole.

#include <filesystem>
#include <stdexcept>

#include "core/fnn_model.hpp"

namespace cncfnn::config {

/// A model file that cannot be read or written; what() names the file.
class ModelFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws ModelFileError; the previous file at `path` is intact on failure.
void save_model_atomic(const std::filesystem::path& path, const core::FnnModel& model);

/// Throws ModelFileError naming the file and the problem (missing, truncated,
/// corrupted, wrong size, wrong version).
[[nodiscard]] core::FnnModel load_model(const std::filesystem::path& path);

}  // namespace cncfnn::config
