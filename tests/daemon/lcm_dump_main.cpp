// Debug helper: capture the daemon's LCM status for N seconds and print
// per-flag and per-controller-flag counts plus every 500th record.
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <map>
#include <vector>

#include "tests/daemon/lcm_capture.hpp"

int main(int argc, char** argv) {
  const double secs = argc > 1 ? std::atof(argv[1]) : 5.0;
  cncfnn::test::LcmCapture cap("udpm://239.255.76.67:7667?ttl=0");
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(secs * 1000)));
  const auto st = cap.status();
  std::map<int, int> ctrl_bits;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const auto& m = st[i].msg;
    for (int b = 0; b < 32; ++b) if (m.controller_flags & (1 << b)) ctrl_bits[b]++;
    if (i % 500 == 0) {
      std::printf("t=%.3f mode=%d F=%.0f raw=%.0f ovr=%d req=%.1f app=%d feed=%.0f ph=%d E=%.3g sup=%x ctrl=%x\n",
                  m.t_ns * 1e-9, m.mode, m.force_n, m.force_raw_n, m.override_cmd_pct, m.override_request_pct,
                  m.override_applied_pct, m.feed_mm_per_min, m.phase, m.cost, m.supervisor_flags, m.controller_flags);
    }
  }
  for (std::size_t i = 0; i < st.size(); ++i) {
    if (st[i].msg.wake_latency_ns > 2'000'000 || st[i].msg.compute_ns > 500'000) {
      std::printf("late: index %zu cycle %lld latency %d us compute %d us mode %d\n", i,
                  static_cast<long long>(st[i].msg.cycle), st[i].msg.wake_latency_ns / 1000,
                  st[i].msg.compute_ns / 1000, st[i].msg.mode);
    }
  }
  std::vector<int> compute;
  for (const auto& x : st) compute.push_back(x.msg.compute_ns / 1000);
  std::sort(compute.begin(), compute.end());
  if (!compute.empty()) {
    std::printf("compute us: p50 %d p99 %d max %d\n", compute[compute.size() / 2],
                compute[compute.size() * 99 / 100], compute.back());
  }
  std::printf("%zu records, size %d bytes\n", st.size(), st.empty() ? 0 : st[0].size_bytes);
  for (auto [b, n] : ctrl_bits) std::printf("controller flag bit %d: %d records\n", b, n);
  for (const auto& e : cap.events()) std::printf("event %s #%lld\n", e.kind.c_str(), static_cast<long long>(e.count));
  return 0;
}
