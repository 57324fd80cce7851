#include "sim/run_report.hpp"

#include <cmath>
#include <cstdio>
#include <functional>

#include "core/learning_phase.hpp"

namespace cncfnn::sim {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string json_number(double v) {
  if (v < 0.0 || !std::isfinite(v)) return "null";
  return fmt("%.6g", v);
}

std::string json_signed(double v) { return std::isfinite(v) ? fmt("%.6g", v) : "null"; }

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

struct Metric {
  const char* label;
  std::function<std::string(const RunSummary&)> value;
};

std::string or_na(double v, const char* f) { return v < 0.0 ? std::string("n/a") : fmt(f, v); }

std::vector<Metric> metrics() {
  return {
      {"completed", [](const RunSummary& r) { return std::string(r.completed ? "yes" : "no"); }},
      {"machining time [s]", [](const RunSummary& r) { return or_na(r.machining_time_s, "%.2f"); }},
      {"peak force [N]", [](const RunSummary& r) { return fmt("%.0f", r.peak_force_n); }},
      {"peak raw resultant [N]", [](const RunSummary& r) { return fmt("%.0f", r.peak_raw_resultant_n); }},
      {"mean overshoot [%]", [](const RunSummary& r) { return fmt("%.1f", r.mean_overshoot_pct); }},
      {"max overshoot [%]", [](const RunSummary& r) { return fmt("%.1f", r.max_overshoot_pct); }},
      {"mean settling time [s]", [](const RunSummary& r) { return or_na(r.mean_settling_time_s, "%.3f"); }},
      {"steady-state error [%]",
       [](const RunSummary& r) { return r.settled_samples == 0 ? "n/a" : fmt("%+.2f", r.steady_state_error_pct); }},
      {"steady-state abs error [%]",
       [](const RunSummary& r) { return r.settled_samples == 0 ? "n/a" : fmt("%.2f", r.steady_state_abs_error_pct); }},
      {"learning time EBP [ms]",
       [](const RunSummary& r) { return or_na(r.learning_time_ebp_s < 0 ? -1.0 : r.learning_time_ebp_s * 1e3, "%.0f"); }},
      {"learning time SN [ms]",
       [](const RunSummary& r) { return or_na(r.learning_time_sn_s < 0 ? -1.0 : r.learning_time_sn_s * 1e3, "%.0f"); }},
      {"A/D fault periods", [](const RunSummary& r) { return std::to_string(r.fault_periods); }},
      {"supervisor events", [](const RunSummary& r) {
         return std::to_string(r.supervisor_events) + (r.feed_hold ? " (feed hold)" : "");
       }},
  };
}

}  // namespace

std::string trace_csv_header() {
  return "t_s,x_mm,axial_depth_mm,radial_depth_mm,fx_n,fy_n,fz_n,controlled_force_n,reference_n,"
         "override_command_pct,override_applied_pct,feed_mm_per_min,phase,cost,fault_flags,cutting,supervisor_mode";
}

std::string trace_csv_row(const TraceRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f,%.3f,%.2f,%.2f,%.2f,%.2f,%.1f,%.0f,%.0f,%.2f,%s,%.6g,%u,%d,%s", r.t_s,
                r.x_mm, r.axial_depth_mm, r.radial_depth_mm, r.fx_n, r.fy_n, r.fz_n, r.controlled_force_n,
                r.reference_n, r.override_command_pct, r.override_applied_pct, r.feed_mm_per_min,
                std::string(core::to_string(r.phase)).c_str(), r.cost, r.fault_flags, r.cutting ? 1 : 0,
                core::to_string(r.supervisor_mode));
  return buf;
}

std::string summary_to_json(const RunSummary& r) {
  std::string j = "{\n";
  const auto field = [&j](const char* k, const std::string& v, bool comma = true) {
    j += std::string("  \"") + k + "\": " + v + (comma ? ",\n" : "\n");
  };
  field("scenario", json_string(r.scenario));
  field("controller", json_string(r.controller));
  field("seed", std::to_string(r.seed));
  field("completed", r.completed ? "true" : "false");
  field("machining_time_s", json_number(r.machining_time_s));
  field("simulated_time_s", json_number(r.simulated_time_s));
  field("wall_time_s", json_number(r.wall_time_s));
  field("reference_n", json_number(r.reference_n));
  field("peak_force_n", json_number(r.peak_force_n));
  field("peak_raw_resultant_n", json_number(r.peak_raw_resultant_n));
  field("mean_overshoot_pct", json_number(r.mean_overshoot_pct));
  field("max_overshoot_pct", json_number(r.max_overshoot_pct));
  field("mean_settling_time_s", json_number(r.mean_settling_time_s));
  field("settled_samples", std::to_string(r.settled_samples));
  field("steady_state_error_pct", r.settled_samples == 0 ? "null" : json_signed(r.steady_state_error_pct));
  field("steady_state_abs_error_pct", r.settled_samples == 0 ? "null" : json_number(r.steady_state_abs_error_pct));
  field("settled_max_abs_error_pct", json_number(r.settled_max_abs_error_pct));
  field("learning_time_ebp_s", json_number(r.learning_time_ebp_s));
  field("learning_time_sn_s", json_number(r.learning_time_sn_s));
  field("fault_periods", std::to_string(r.fault_periods));
  field("supervisor_events", std::to_string(r.supervisor_events));
  field("feed_hold", r.feed_hold ? "true" : "false");
  j += "  \"depth_changes\": [";
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    const DepthEvent& e = r.events[i];
    j += i == 0 ? "\n" : ",\n";
    j += std::string("    {\"x_mm\": ") + json_signed(e.x_mm) + ", \"t_s\": " + json_number(e.t_s) +
         ", \"depth_before_mm\": " + json_number(e.depth_before_mm) +
         ", \"depth_after_mm\": " + json_number(e.depth_after_mm) + ", \"peak_force_n\": " + json_number(e.peak_force_n) +
         ", \"overshoot_pct\": " + json_number(e.overshoot_pct) +
         ", \"settling_time_s\": " + json_number(e.settling_time_s) +
         ", \"steady_state_error_pct\": " + json_signed(e.steady_state_error_pct) + "}";
  }
  j += r.events.empty() ? "]\n" : "\n  ]\n";
  return j + "}\n";
}

std::string comparison_table(const std::vector<RunSummary>& runs) {
  const std::vector<Metric> ms = metrics();
  std::string out;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%-26s", "");
  out = buf;
  for (const RunSummary& r : runs) {
    std::snprintf(buf, sizeof buf, "%12s", r.controller.c_str());
    out += buf;
  }
  out += "\n";
  for (const Metric& m : ms) {
    std::snprintf(buf, sizeof buf, "%-26s", m.label);
    out += buf;
    for (const RunSummary& r : runs) {
      std::snprintf(buf, sizeof buf, "%12s", m.value(r).c_str());
      out += buf;
    }
    out += "\n";
  }
  return out;
}

std::string comparison_markdown(const std::vector<RunSummary>& runs) {
  std::string out = "| scenario `";
  out += runs.empty() ? std::string() : runs.front().scenario;
  out += "` |";
  for (const RunSummary& r : runs) {
    out += " ";
    out += r.controller;
    out += " |";
  }
  out += "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) out += "---:|";
  out += "\n";
  for (const Metric& m : metrics()) {
    out += "| ";
    out += m.label;
    out += " |";
    for (const RunSummary& r : runs) {
    out += " ";
    out += m.value(r);
    out += " |";
  }
    out += "\n";
  }
  return out;
}

std::string overshoot_markdown(const std::vector<RunSummary>& runs, const RunSummary& floor) {
  std::string out = "| depth change [mm] | at x [mm] |";
  for (const RunSummary& r : runs) {
    out += " ";
    out += r.controller;
    out += " [%] |";
  }
  out += " floor [%] |\n|---|---:|";
  for (std::size_t i = 0; i <= runs.size(); ++i) out += "---:|";
  out += "\n";
  char buf[64];
  for (std::size_t e = 0; e < floor.events.size(); ++e) {
    const DepthEvent& f = floor.events[e];
    if (!(f.depth_after_mm > f.depth_before_mm)) continue;  // overshoot is scored on step-ups
    std::snprintf(buf, sizeof buf, "| %.2f -> %.2f | %.1f |", f.depth_before_mm, f.depth_after_mm, f.x_mm);
    out += buf;
    for (const RunSummary& r : runs) {
      if (e < r.events.size()) {
        std::snprintf(buf, sizeof buf, " %.1f |", r.events[e].overshoot_pct);
      } else {
        std::snprintf(buf, sizeof buf, " n/a |");
      }
      out += buf;
    }
    // At entry from air the device is not armed (nothing was settled): no floor.
    if (f.depth_before_mm > 0.0) {
      std::snprintf(buf, sizeof buf, " %.1f |\n", f.overshoot_pct);
    } else {
      std::snprintf(buf, sizeof buf, " n/a |\n");
    }
    out += buf;
  }
  return out;
}

}  // namespace cncfnn::sim
