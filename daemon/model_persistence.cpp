#include "daemon/model_persistence.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include "config/model_store.hpp"

namespace cncfnn::daemon {

namespace {

std::string describe(const core::FnnShape& s) {
  auto count = [](int n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); };
  return count(s.inputs, "input") + ", " + count(s.terms, "term") + ", " + count(s.outputs, "output") + ", t-norm " +
         std::string(core::to_string(s.tnorm)) + ", membership " + core::membership_list(s);
}

/// rename(from, to) unless `to` exists (errno EEXIST then).
bool rename_no_replace(const std::filesystem::path& from, const std::filesystem::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS) return false;
  // The filesystem has no RENAME_NOREPLACE: link() fails with EEXIST as well.
  if (::link(from.c_str(), to.c_str()) != 0) return false;
  if (::unlink(from.c_str()) != 0) {
    const int saved = errno;
    ::unlink(to.c_str());  // the original is still there: undo the copy
    errno = saved;
    return false;
  }
  return true;
}

}  // namespace

KeptAside keep_aside(const std::filesystem::path& path) {
  const auto now =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string base = path.string() + ".bad-" + std::to_string(now);
  KeptAside r;
  for (int n = 1; n <= 1000; ++n) {
    const std::filesystem::path to = n == 1 ? base : base + "-" + std::to_string(n);
    if (rename_no_replace(path, to)) {
      r.moved = true;
      r.to = to;
      r.message = "kept aside as " + to.string();
      return r;
    }
    if (errno != EEXIST) {
      r.message = std::string("could not move it aside: ") + std::strerror(errno);
      return r;
    }
  }
  r.message = "could not move it aside: 1000 files " + base + "* exist";
  return r;
}

WarmStartResult load_warm_start(const std::filesystem::path& path, const core::FnnShape& expected_shape) {
  WarmStartResult r;
  r.stale_temp_files_removed = config::remove_stale_temp_files(path);
  std::string removed;
  if (!r.stale_temp_files_removed.empty()) {
    removed = "; removed " + std::to_string(r.stale_temp_files_removed.size()) +
              " temporary file(s) of killed saves (" + r.stale_temp_files_removed.front().filename().string() +
              (r.stale_temp_files_removed.size() > 1 ? ", ...)" : ")");
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    r.message = "no persisted model at " + path.string() + ": starting from the default model" + removed;
    return r;
  }
  try {
    core::FnnModel m = config::load_model(path);
    // Valid but made for another controller: learned data all the same, so
    // it is kept aside like a corrupt file rather than overwritten by the next save.
    if (!(m.shape == expected_shape)) {
      throw std::invalid_argument("model file " + path.string() + ": shape (" + describe(m.shape) +
                                  ") does not fit this controller (" + describe(expected_shape) + ")");
    }
    r.model = std::move(m);
    r.message = "warm start from " + path.string() + removed;
  } catch (const std::exception& e) {
    const KeptAside aside = keep_aside(path);
    r.rejected = true;
    r.bad_file_kept_aside = aside.moved;
    r.kept_aside_as = aside.to;
    r.message = std::string("persisted model rejected (") + e.what() + "); " + aside.message +
                "; starting from the default model" + removed;
  }
  return r;
}

}  // namespace cncfnn::daemon
