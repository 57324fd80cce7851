// cncfnn-sim coupled: two PI pairings and the robust neuro-fuzzy controller
// (both laws, and with adaptation off) on one coupled cut; one table (stdout and Markdown), CSV traces
// and a gnuplot figure.
#include "tools/cncfnn_sim_coupled.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

#include "config/config_error.hpp"
#include "sim/coupled_controllers.hpp"
#include "sim/coupled_runner.hpp"
#include "sim/coupled_scenario.hpp"

namespace cncfnn::tools {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

enum class EventValue { kOvershoot, kPeakDeviation, kRecovery };

std::string event_value(const sim::CoupledSummary& s, const std::string& kind, bool force, EventValue what,
                        double window_s) {
  for (const sim::CoupledEvent& e : s.events) {
    if (e.kind != kind || e.t_s < 0.0) continue;
    switch (what) {
      case EventValue::kOvershoot:
        return fmt("%.1f", force ? e.force_overshoot_pct : e.power_overshoot_pct);
      case EventValue::kPeakDeviation:
        return fmt("%.1f", force ? e.force_peak_dev_pct : e.power_peak_dev_pct);
      case EventValue::kRecovery: {
        const double r = force ? e.force_recovery_s : e.power_recovery_s;
        return r >= window_s - 0.02 ? "> " + fmt("%.0f", window_s) : fmt("%.2f", r);
      }
    }
  }
  return "n/a";
}

std::string markdown_table(const std::vector<sim::CoupledSummary>& runs, double window_s) {
  std::string t =
      "| controller | F rms err % | P rms err % | F peak err % | P peak err % | F rms quiet % | P rms quiet % | "
      "depth step: F overshoot % | P overshoot % | F back in band s | P back in band s | "
      "F-ref step: peak P dev % | P-ref step: peak F dev % | machining time s | "
      "mean feed % | mean spindle % | completed, bounded |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  using enum EventValue;
  for (const sim::CoupledSummary& s : runs) {
    t += "| " + s.controller + " | " + fmt("%.2f", s.force_rms_error_pct) + " | " + fmt("%.2f", s.power_rms_error_pct) +
         " | " + fmt("%.1f", s.force_peak_error_pct) + " | " + fmt("%.1f", s.power_peak_error_pct) + " | " +
         fmt("%.2f", s.force_rms_quiet_pct) + " | " + fmt("%.2f", s.power_rms_quiet_pct) + " | " +
         event_value(s, "depth", true, kOvershoot, window_s) + " | " +
         event_value(s, "depth", false, kOvershoot, window_s) + " | " +
         event_value(s, "depth", true, kRecovery, window_s) + " | " +
         event_value(s, "depth", false, kRecovery, window_s) + " | " +
         event_value(s, "force_ref", false, kPeakDeviation, window_s) + " | " +
         event_value(s, "power_ref", true, kPeakDeviation, window_s) + " | " +
         fmt("%.2f", s.machining_time_s) + " | " + fmt("%.1f", s.mean_feed_pct) + " | " +
         fmt("%.1f", s.mean_spindle_pct) + " | " + (s.completed ? "yes" : "no") + ", " + (s.bounded ? "yes" : "no") +
         " |\n";
  }
  return t;
}

void write_trace(const std::filesystem::path& path, const std::vector<sim::CoupledTraceRow>& rows) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "t_s,x_mm,axial_depth_mm,force_n,force_ref_n,power_w,true_power_w,power_ref_w,feed_cmd_pct,spindle_cmd_pct,"
         "feed_applied_pct,spindle_applied_pct,feed_mm_per_min,spindle_rpm,flags,cutting\n";
  char line[512];
  for (const sim::CoupledTraceRow& r : rows) {
    std::snprintf(line, sizeof line, "%.4f,%.3f,%.3f,%.2f,%.2f,%.2f,%.2f,%.2f,%.0f,%.0f,%.0f,%.0f,%.2f,%.2f,%u,%d\n",
                  r.t_s, r.x_mm, r.axial_depth_mm, r.force_n, r.force_ref_n, r.power_w, r.true_power_w, r.power_ref_w,
                  r.feed_cmd_pct, r.spindle_cmd_pct, r.feed_applied_pct, r.spindle_applied_pct, r.feed_mm_per_min,
                  r.spindle_rpm, r.flags, r.cutting ? 1 : 0);
    out << line;
  }
}

void write_plot(const std::filesystem::path& dir, const std::string& name, const std::vector<std::string>& labels) {
  const auto script = dir / (name + ".gp");
  std::ofstream gp(script);
  const char* colours[] = {"#7f7f7f", "#1f77b4", "#2ca02c", "#d62728", "#ff7f0e"};
  gp << "set terminal pngcairo size 1400,1100 font ',10'\n"
     << "set output '" << (dir / (name + ".png")).string() << "'\n"
     << "set datafile separator ','\nset key autotitle columnhead noenhanced\nset grid\nset termoption noenhanced\n"
     << "set multiplot layout 3,1 title '" << name << ": force and spindle power through feed and spindle override'\n"
     << "set xlabel 't (s)'\n";
  auto series = [&](const std::string& title, const std::string& ylabel, int col, int ref_col, int col2,
                    const std::string& yrange) {
    gp << "set title '" << title << "'\nset ylabel '" << ylabel << "'\nset yrange " << yrange << "\nplot ";
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const std::string file = (dir / (name + "-" + labels[i] + ".csv")).string();
      if (i > 0) gp << ", ";
      gp << "'" << file << "' u 1:" << col << " w l lw 1.5 lc rgb '" << colours[i % 5] << "' t '" << labels[i]
         << (col2 > 0 ? " feed" : "") << "'";
      if (col2 > 0) {
        gp << ", '" << file << "' u 1:" << col2 << " w l dt 2 lw 1.5 lc rgb '" << colours[i % 5] << "' t '"
           << labels[i] << " spindle'";
      }
    }
    if (ref_col > 0) {
      gp << ", '" << (dir / (name + "-" + labels.back() + ".csv")).string() << "' u 1:" << ref_col
         << " w l lw 2 lc rgb 'black' t 'reference (prefiltered)'";
    }
    gp << "\n";
  };
  series("(a) tooth-peak resultant force", "N", 4, 5, 0, "[0:2500]");
  series("(b) spindle power, load meter", "W", 6, 8, 0, "[0:3500]");
  series("(c) overrides applied: feed solid, spindle dashed", "%", 11, 0, 12, "[0:210]");
  gp << "unset multiplot\n";
  gp.close();
  const std::string cmd = "gnuplot '" + script.string() + "'";
  if (std::system(cmd.c_str()) != 0) std::cerr << "warning: gnuplot failed on " << script << "\n";
}

}  // namespace

CLI::App* add_coupled_subcommand(CLI::App& app, CoupledCommand& cmd) {
  CLI::App* c = app.add_subcommand(
      "coupled", "force and spindle power through feed and spindle override: two PI pairings vs the robust NFC");
  c->add_option("scenario", cmd.scenario, "coupled scenario file (scenarios/coupled/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--out-dir", cmd.out_dir, "directory for traces and the figure");
  c->add_option("--markdown", cmd.markdown, "also write the table as Markdown to this file");
  c->add_flag("!--no-plots", cmd.plots, "skip gnuplot");
  return c;
}

int run_coupled_command(const CoupledCommand& cmd, const std::string& materials_path) {
  try {
    const sim::CoupledScenario s = sim::load_coupled_scenario(cmd.scenario, materials_path);
    const std::filesystem::path dir(cmd.out_dir);
    std::filesystem::create_directories(dir);
    const sim::CutJacobian j = sim::nominal_jacobian(s);
    const double g11 = j.force_n_per_pct[0], g12 = j.force_n_per_pct[1];
    const double g21 = j.power_w_per_pct[0], g22 = j.power_w_per_pct[1];
    std::printf("nominal gains at 100 %% / 100 %% on the first segment: dF/dfeed %.2f N/%%, dF/dspindle %.2f N/%%, "
                "dP/dfeed %.2f W/%%, dP/dspindle %.2f W/%%; RGA lambda11 (feed-force pairing) %.3f\n",
                g11, g12, g21, g22, g11 * g22 / (g11 * g22 - g12 * g21));

    std::vector<std::unique_ptr<sim::CoupledController>> controllers;
    controllers.push_back(std::make_unique<sim::TwoLoopPiController>(sim::LoopPairing::kDiagonal, s.pi_diagonal, s.loop));
    controllers.push_back(std::make_unique<sim::TwoLoopPiController>(sim::LoopPairing::kCrossed, s.pi_crossed, s.loop));
    controllers.push_back(std::make_unique<sim::RobustCoupledController>(core::RobustAdaptationLaw::kGradient, s, j));
    controllers.push_back(std::make_unique<sim::RobustCoupledController>(core::RobustAdaptationLaw::kRobust, s, j));
    controllers.push_back(
        std::make_unique<sim::RobustCoupledController>(core::RobustAdaptationLaw::kGradient, s, j, false));

    std::vector<sim::CoupledSummary> runs;
    std::vector<std::string> labels;
    for (auto& c : controllers) {
      std::vector<sim::CoupledTraceRow> rows;
      rows.reserve(static_cast<std::size_t>(s.time_limit_s / s.loop.trace_period_s) + 2);
      runs.push_back(sim::run_coupled(s, *c, [&rows](const sim::CoupledTraceRow& r) { rows.push_back(r); }));
      labels.emplace_back(c->name());
      write_trace(dir / (s.name + "-" + labels.back() + ".csv"), rows);
    }
    const std::string table = markdown_table(runs, s.loop.event_window_s);
    std::cout << table;
    if (!cmd.markdown.empty()) {
      std::ofstream md(cmd.markdown);
      if (!md) throw std::runtime_error("cannot write " + cmd.markdown);
      md << table;
    }
    if (cmd.plots) write_plot(dir, s.name, labels);
    return 0;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cncfnn-sim coupled: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace cncfnn::tools
