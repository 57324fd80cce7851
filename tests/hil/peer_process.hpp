#pragma once
// Starts tools/cncfnn-canpeer as a child process for the HIL tests and
// collects its exit counters (key=value on stdout).

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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

/// Force samples the peer produced for [a_s, b_s) of its time line at
/// `rate_hz` (sample i due at (i + 1) / rate_hz): those due minus those it
/// skipped because it fell behind real time ("skipped_spans=first:count,..."
/// in its output). -1 if the peer did not report its skips.
inline long peer_samples_produced(const std::string& out, double rate_hz, double a_s, double b_s) {
  const auto at = out.find("skipped_spans=");
  if (at == std::string::npos || peer_counter(out, "skipped_spans_lost") != 0.0) return -1;
  // Every index below force_sent + samples_skipped was sent or skipped; a
  // peer that stalled into its end never got to the rest.
  const auto handled = static_cast<long long>(peer_counter(out, "force_sent") + peer_counter(out, "samples_skipped"));
  const auto lo = std::min(handled, static_cast<long long>(std::ceil(a_s * rate_hz)) - 1);  // first due at/after a_s
  const auto hi = std::min(handled, static_cast<long long>(std::ceil(b_s * rate_hz)) - 1);  // first due at/after b_s
  long long produced = hi - lo;
  std::size_t pos = at + 14;
  while (pos < out.size() && out[pos] >= '0' && out[pos] <= '9') {
    std::size_t used = 0;
    const long long first = std::stoll(out.substr(pos), &used);
    pos += used + 1;  // ':'
    const long long count = std::stoll(out.substr(pos), &used);
    pos += used + 1;  // ','
    produced -= std::max(0LL, std::min(hi, first + count) - std::max(lo, first));
  }
  return static_cast<long>(produced);
}

}  // namespace cncfnn::test
