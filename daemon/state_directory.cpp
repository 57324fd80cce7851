#include "daemon/state_directory.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

namespace cncfnn::daemon {

namespace fs = std::filesystem;

void check_state_directory_writable(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw StateDirectoryError("state directory " + dir.string() + " does not exist and cannot be created: " +
                              ec.message());
  }
  if (!fs::is_directory(dir, ec)) throw StateDirectoryError("state directory " + dir.string() + " is not a directory");
  const fs::path probe = dir / (".cncfnnd-write-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw StateDirectoryError("state directory " + dir.string() + " is not writable (the model could not be saved): " +
                              std::strerror(errno));
  }
  // One byte written and synced: a full file system fails here, not at the final save.
  const bool wrote = ::write(fd, "x", 1) == 1 && ::fsync(fd) == 0;
  const int write_errno = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!wrote) {
    throw StateDirectoryError("state directory " + dir.string() + " is not writable (the model could not be saved): " +
                              std::strerror(write_errno));
  }
}

StateDirectoryLock::StateDirectoryLock(const fs::path& dir) {
  const fs::path file = dir / kFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd_ < 0) {
    throw StateDirectoryError("cannot open the lock file " + file.string() + ": " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd_, buf, sizeof(buf) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("unknown");
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw StateDirectoryError("state directory " + dir.string() + " is in use by another cncfnnd (pid " + pid +
                                ", lock " + file.string() + "); one daemon per state directory");
    }
    throw StateDirectoryError("cannot lock " + file.string() + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; only the message of a second daemon is poorer.
  }
}

StateDirectoryLock::~StateDirectoryLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace cncfnn::daemon
