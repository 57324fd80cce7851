// cncfnn-lcm2csv: turns an LCM log of the daemon (lcm-logger) into the CSV
// trace layout of cncfnn-sim, so that scripts/plot-trace.sh plots a recorded
// machine run like a simulated one. Columns the daemon does not know (path
// position, cut depth) are written as nan; the raw resultant goes into fx_n
// with fy_n = fz_n = 0, so the plot's raw resultant is the daemon's.
//   cncfnn-lcm2csv LOG [OUT.csv]   (OUT defaults to standard output)
#include <CLI/CLI.hpp>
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
  CLI::App app{"cncfnn-lcm2csv: LCM log of cncfnnd (CNCFNN_STATUS) -> cncfnn-sim trace CSV"};
  app.set_version_flag("--version", CNCFNN_VERSION);
  std::string log_path, out_path;
  app.add_option("LOG", log_path, "LCM log file (lcm-logger)")->required();
  app.add_option("OUT", out_path, "CSV file to write (default: standard output)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;  // usage errors: 2, as before
  }
  lcm::LogFile log(log_path, "r");
  if (!log.good()) {
    std::fprintf(stderr, "cncfnn-lcm2csv: %s: cannot open as an LCM log\n", log_path.c_str());
    return 2;
  }
  FILE* out = out_path.empty() ? stdout : std::fopen(out_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "cncfnn-lcm2csv: %s: cannot create\n", out_path.c_str());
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
