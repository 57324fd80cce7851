#include "daemon/model_persistence.hpp"

#include <chrono>
#include <system_error>

#include "config/model_store.hpp"

namespace cncfnn::daemon {

WarmStartResult load_warm_start(const std::filesystem::path& path) {
  WarmStartResult r;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    r.message = "no persisted model at " + path.string() + ": starting from the default model";
    return r;
  }
  try {
    r.model = config::load_model(path);
    r.message = "warm start from " + path.string();
  } catch (const std::exception& e) {
    const auto now = std::chrono::duration_cast<std::chrono::seconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count();
    const std::filesystem::path aside = path.string() + ".bad-" + std::to_string(now);
    std::filesystem::rename(path, aside, ec);
    r.bad_file_kept_aside = !ec;
    r.message = std::string("persisted model rejected (") + e.what() + "); " +
                (ec ? "could not move it aside: " + ec.message() : "kept aside as " + aside.string()) +
                "; starting from the default model";
  }
  return r;
}

}  // namespace cncfnn::daemon
