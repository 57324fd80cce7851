#pragma once
// The state directory at start, before any hardware is touched: it must
// exist or be creatable and be writable (else the final save would fail
// after the cut), and only one daemon may use it at a time.

#include <filesystem>
#include <stdexcept>

namespace cncfnn::daemon {

/// Start-up refused because of the state directory; the message names it.
class StateDirectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Creates `dir` if missing, then creates and removes a probe file in it.
/// Throws StateDirectoryError naming the directory and the reason.
void check_state_directory_writable(const std::filesystem::path& dir);

/// flock(LOCK_EX) on `dir`/cncfnnd.lock for the daemon's life, with its pid
/// in the file. The kernel drops the lock when the process ends, however it ends.
class StateDirectoryLock {
 public:
  static constexpr const char* kFileName = "cncfnnd.lock";
  /// Throws StateDirectoryError naming the directory and the other daemon's pid.
  explicit StateDirectoryLock(const std::filesystem::path& dir);
  ~StateDirectoryLock();
  StateDirectoryLock(const StateDirectoryLock&) = delete;
  StateDirectoryLock& operator=(const StateDirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace cncfnn::daemon
