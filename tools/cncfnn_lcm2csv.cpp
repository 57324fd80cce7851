// cncfnn-lcm2csv: turns an LCM log of the daemon (lcm-logger) into the CSV
// trace layout of cncfnn-sim, so that scripts/plot-trace.sh plots a recorded
// machine run like a simulated one. Columns the daemon does not know (path
// position, cut depth) are written as nan; the raw resultant goes into fx_n
// with fy_n = fz_n = 0, so the plot's raw resultant is the daemon's.
//   cncfnn-lcm2csv LOG [OUT.csv]   (OUT defaults to standard output)
#include <lcm/lcm-cpp.hpp>

#include <cinttypes>
#include <cstdio>
#include <string>

#include "cncfnn_lcm/status_t.hpp"
#include "core/safety_supervisor.hpp"
#include "sim/run_report.hpp"

namespace {

const char* phase_name(int phase) {
  switch (phase) {
    case 1: return "ebp";
    case 2: return "sn";
    case 3: return "converged";
    default: return "frozen";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s LOG [OUT.csv]\n", argv[0]);
    return 2;
  }
  lcm::LogFile log(argv[1], "r");
  if (!log.good()) {
    std::fprintf(stderr, "cncfnn-lcm2csv: %s: cannot open as an LCM log\n", argv[1]);
    return 2;
  }
  FILE* out = argc == 3 ? std::fopen(argv[2], "w") : stdout;
  if (out == nullptr) {
    std::fprintf(stderr, "cncfnn-lcm2csv: %s: cannot create\n", argv[2]);
    return 2;
  }
  std::fprintf(out, "%s\n", cncfnn::sim::trace_csv_header().c_str());  // the simulator's columns: one plot script
  long rows = 0, undecodable = 0;
  std::int64_t t0 = -1;
  constexpr int kModeControl = static_cast<int>(cncfnn::core::SupervisorMode::kControl);
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev != nullptr; ev = log.readNextEvent()) {
    if (ev->channel != "CNCFNN_STATUS") continue;
    cncfnn_lcm::status_t s{};
    if (s.decode(ev->data, 0, ev->datalen) < 0) {
      ++undecodable;
      continue;
    }
    if (t0 < 0) t0 = s.t_ns;
    std::fprintf(out, "%.4f,nan,nan,nan,%.2f,0,0,%.2f,%.1f,%d,%d,%.2f,%s,%.6g,%d,%d,%s\n",
                 static_cast<double>(s.t_ns - t0) * 1e-9, s.force_raw_n, s.force_n, s.reference_n,
                 s.override_cmd_pct, s.override_applied_pct, s.feed_mm_per_min, phase_name(s.phase), s.cost,
                 s.sensor_faults, s.mode == kModeControl ? 1 : 0,
                 cncfnn::core::to_string(static_cast<cncfnn::core::SupervisorMode>(s.mode)));
    ++rows;
  }
  if (out != stdout) std::fclose(out);
  std::fprintf(stderr, "cncfnn-lcm2csv: %ld status records, %ld undecodable\n", rows, undecodable);
  return rows > 0 ? 0 : 1;
}
