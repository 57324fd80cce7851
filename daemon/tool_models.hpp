#pragma once
// One learned model per tool (the tool table's `model`), service side: which
// file the live model belongs to, the next tool's model read from its file
// (or the config's default model when the tool has none yet) and offered to
// the loop through the ModelExchange, and the old tool's model saved to its
// file once the loop has swapped. A file that cannot be read as a model of
// this controller is kept aside (never overwritten) and the tool starts from
// the default model. Not real-time: reads and writes files, allocates.

#include <spdlog/logger.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/fnn_feed_controller.hpp"
#include "core/fnn_model.hpp"
#include "daemon/model_exchange.hpp"

namespace cncfnn::daemon {

class ToolModels {
 public:
  /// `live` is the controller the loop runs (read here only at construction,
  /// for its configuration and shape); `live_file` the file its model came from.
  ToolModels(ModelExchange& exchange, const core::FnnFeedController& live, std::filesystem::path state_dir,
             std::filesystem::path live_file, spdlog::logger& log);

  /// The file a snapshot of `generation` is saved to; empty for one it cannot
  /// tell (never the other tool's file).
  [[nodiscard]] std::filesystem::path file_for(std::uint64_t generation) const;
  /// The file the live model is saved to (after finish(): the final save's).
  [[nodiscard]] const std::filesystem::path& live_file() const noexcept { return live_file_; }
  [[nodiscard]] const core::FnnShape& shape() const noexcept { return fresh_.shape; }
  /// A change is in flight: offer() must wait.
  [[nodiscard]] bool busy() const noexcept { return exchange_.state() != ModelExchange::kIdle; }
  /// The model a tool with `file_name` (in the state directory) runs, from
  /// the next cycle on. Nothing to do when it is the live one already (or the
  /// one in flight). Returns what happened, for the log and the reply; "" when
  /// nothing changes. Precondition: !busy().
  std::string offer(const std::string& file_name);
  /// Service tick: a swap the loop made is finished (old model saved). Returns
  /// the log line, "" when nothing happened.
  std::string poll();
  /// After the loop stopped: an offer not taken goes back, a swap is finished.
  void finish();

 private:
  ModelExchange& exchange_;
  core::FnnFeedController scratch_;  // loads a file as the live controller would (anchors located)
  core::FnnModel fresh_;             // the config's default model: a tool's first
  std::filesystem::path state_dir_;
  std::filesystem::path live_file_;
  std::filesystem::path pending_file_;  // offered or taken, not yet released
  std::uint64_t generation_ = 0;        // of the live model, as the loop counts them
  spdlog::logger& log_;
};

}  // namespace cncfnn::daemon
