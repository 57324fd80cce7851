#pragma once
// Starts tools/cncfnn-canpeer as a child process for the HIL tests and
// collects its exit counters (key=value on stdout).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

extern char** environ;

namespace cncfnn::test {

struct PeerProcess {
  pid_t pid = -1;
  int out_fd = -1;  // the peer's stdout (its counters at exit)
};

inline PeerProcess spawn_peer(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) return {};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  PeerProcess p;
  if (posix_spawn(&p.pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) p.pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  p.out_fd = fds[0];
  return p;
}

/// Waits for the peer, echoes its output, returns its wait status and its
/// longest stall (max_step_gap_ms, -1 if not reported) in `stall_ms`; its
/// output in `output` if given.
inline int finish_peer(const PeerProcess& p, double& stall_ms, std::string* output = nullptr) {
  std::string out;
  char buf[512];
  for (ssize_t n; (n = read(p.out_fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  close(p.out_fd);
  int wstatus = 0;
  waitpid(p.pid, &wstatus, 0);
  std::printf("%s", out.c_str());
  stall_ms = -1.0;
  if (const auto at = out.find("max_step_gap_ms="); at != std::string::npos) {
    stall_ms = std::stod(out.substr(at + 16));
  }
  if (output != nullptr) *output = out;
  return wstatus;
}

/// The number after "key=" in the peer's exit counters, NaN if absent.
inline double peer_counter(const std::string& out, const std::string& key) {
  const auto at = out.find(" " + key + "=");
  return at == std::string::npos ? std::nan("") : std::stod(out.substr(at + key.size() + 2));
}

}  // namespace cncfnn::test
