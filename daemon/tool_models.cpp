#include "daemon/tool_models.hpp"

#include <spdlog/fmt/fmt.h>

#include "config/model_store.hpp"
#include "daemon/model_persistence.hpp"

namespace cncfnn::daemon {

ToolModels::ToolModels(ModelExchange& exchange, const core::FnnFeedController& live, std::filesystem::path state_dir,
                       std::filesystem::path live_file, spdlog::logger& log)
    : exchange_(exchange),
      scratch_(live.config()),
      fresh_(core::FnnFeedController(live.config()).model()),
      state_dir_(std::move(state_dir)),
      live_file_(std::move(live_file)),
      log_(log) {}

std::filesystem::path ToolModels::file_for(std::uint64_t generation) const {
  if (generation == generation_) return live_file_;
  if (generation == generation_ + 1 && !pending_file_.empty()) return pending_file_;  // taken, not yet polled
  return {};
}

std::string ToolModels::offer(const std::string& file_name) {
  const std::filesystem::path file = state_dir_ / file_name;
  if (file == live_file_ && pending_file_.empty()) return "";
  ModelSnapshot* slot = exchange_.try_begin_offer();
  if (slot == nullptr) return "";  // precondition broken: busy
  std::string what;
  const WarmStartResult warm = load_warm_start(file, fresh_.shape);
  core::FnnModel model = fresh_;
  if (warm.model) {
    model = *warm.model;
    what = fmt::format("model {} ({} learning updates)", file.filename().string(), model.learner.updates);
  } else if (warm.rejected) {
    log_.warn("{}", warm.message);
    what = fmt::format("model {} unreadable, kept aside: the default model", file.filename().string());
  } else {
    what = fmt::format("model {} (new: the default model)", file.filename().string());
  }
  try {
    scratch_.load_model(model);  // checks the fit, locates FNN5 anchors a file may lack
  } catch (const std::exception& e) {
    log_.warn("model {} does not fit this controller ({}); {}; the default model", file.string(), e.what(),
              keep_aside(file).message);
    scratch_.load_model(fresh_);
    what = fmt::format("model {} did not fit, kept aside: the default model", file.filename().string());
  }
  fill_snapshot(scratch_, 0, generation_ + 1, *slot);
  pending_file_ = file;
  exchange_.offer();
  return what;
}

std::string ToolModels::poll() {
  const ModelExchange::State s = exchange_.state();
  if (s == ModelExchange::kRefused) {
    exchange_.release();
    const std::string m = fmt::format("model {} was refused by the loop (it does not fit): model {} stays live",
                                      pending_file_.string(), live_file_.string());
    pending_file_.clear();
    return m;
  }
  if (s != ModelExchange::kTaken) return "";
  const ModelSnapshot& old = exchange_.outgoing();
  std::string saved;
  try {
    config::save_model_atomic(live_file_, core::FnnModel{fresh_.shape, old.params, old.we_initial, old.learner,
                                                         {old.covariance}});
    saved = fmt::format("the previous tool's model saved to {}", live_file_.string());
  } catch (const std::exception& e) {
    saved = fmt::format("the previous tool's model NOT saved (its last periodic save stands): {}", e.what());
    log_.error("{}", saved);
  }
  exchange_.release();
  const std::string m = fmt::format("model {} live; {}", pending_file_.string(), saved);
  live_file_ = pending_file_;
  pending_file_.clear();
  ++generation_;
  return m;
}

void ToolModels::finish() {
  if (exchange_.try_withdraw()) {
    pending_file_.clear();
    return;
  }
  const std::string m = poll();
  if (!m.empty()) log_.info("{}", m);
}

}  // namespace cncfnn::daemon
