#pragma once
// Check results of one HIL attempt, collected instead of reported at once, so
// that a run the VM starved (the host did not run it for a while) can be
// shown and repeated once; see the tests that use it.

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace cncfnn::test {

class Checks {
 public:
  class Entry {
   public:
    Entry(std::vector<std::string>& out, bool ok, const char* what, int line) : out_(out), ok_(ok) {
      if (!ok_) s_ << "line " << line << ": " << what << ": ";
    }
    Entry(const Entry&) = delete;
    Entry& operator=(const Entry&) = delete;
    ~Entry() {
      if (!ok_) out_.push_back(s_.str());
    }
    template <typename T>
    Entry& operator<<(const T& v) {
      if (!ok_) s_ << v;
      return *this;
    }

   private:
    std::vector<std::string>& out_;
    bool ok_;
    std::ostringstream s_;
  };
  Entry check(bool ok, const char* what, int line) { return Entry(failed_, ok, what, line); }
  [[nodiscard]] const std::vector<std::string>& failed() const { return failed_; }

 private:
  std::vector<std::string> failed_;
};
#define HIL_CHECK(checks, cond) (checks).check((cond), #cond, __LINE__)

/// Runs `attempt(n, checks)`, which returns the longest stall of the
/// emulation it saw (ms). A failed first attempt that saw a stall above
/// `starved_ms` is printed and repeated once; a failure without such a stall,
/// a second failure, or any failure on a host with CAN is reported to gtest.
template <typename Attempt>
void run_with_one_repeat_if_starved(const char* tag, bool on_can_host, double starved_ms, Attempt attempt) {
  for (int n = 1; n <= 2; ++n) {
    Checks c;
    const double stall_ms = attempt(n, c);
    if (c.failed().empty()) {
      std::printf("%s attempt %d passed (longest emulation stall %.0f ms)\n", tag, n, stall_ms);
      return;
    }
    if (n == 1 && !on_can_host && stall_ms > starved_ms) {
      std::printf("%s attempt 1 FAILED while the VM was starved (longest stall %.0f ms > %.0f ms):\n", tag, stall_ms,
                  starved_ms);
      for (const auto& f : c.failed()) std::printf("%s   %s\n", tag, f.c_str());
      std::printf("%s repeating once\n", tag);
      continue;
    }
    for (const auto& f : c.failed()) ADD_FAILURE() << f;
    return;
  }
}

}  // namespace cncfnn::test
