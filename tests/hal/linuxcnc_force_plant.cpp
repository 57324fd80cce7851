// Test plant of linuxcnc_closed_loop_test.sh: a userspace HAL component that
// turns LinuxCNC's own motion into cutting force with the project's force
// model (sim::MillingForceModel, the default scenario's machine: Ti6Al4V,
// 20 mm two-flute ball-end mill) over a stock the test defines. Usage:
//   linuxcnc_force_plant NAME MATERIALS_YAML LOG START:END:TOP ...
// Each START:END:TOP is a stretch of stock (x in mm) whose top surface is at
// Z = TOP: a tool tip at Z cuts TOP - Z deep there (a slot: radial depth = D).
// Pins (NAME.): in x-pos, z-pos (joint feedback), velocity (path, mm/s),
// spindle-rpm, adaptive-feed, feed-override (for the log only); out force-x,
// force-y, force-z (N, with 1 N rms noise: a real amplifier's floor, which
// also keeps the supervisor's flatline check quiet in air), seq (+1 per sample).
// Every 1 ms: the spindle angle advances with spindle-rpm, the feed per tooth
// is velocity / (teeth x rpm), the force is the model's at the joint position.
// LOG gets one line per tooth period: "t_s x_mm z_mm depth_mm vel_mm_s
// adaptive_feed_min adaptive_feed feed_override peak_n" (peak: the
// noise-free tooth-peak resultant in the cutting plane, what the daemon
// controls; adaptive_feed_min: the smallest of the tooth's 1 ms samples).
// The log is written when SIGTERM (or halcmd unload) ends it.
#include <hal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numbers>
#include <string>
#include <vector>

#include "sim/cut_geometry.hpp"
#include "sim/material.hpp"
#include "sim/milling_force_model.hpp"
#include "sim/rng.hpp"
#include "sim/scenario.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Slots {
  hal_float_t* x_pos;
  hal_float_t* z_pos;
  hal_float_t* velocity;
  hal_float_t* spindle_rpm;
  hal_float_t* adaptive_feed;
  hal_float_t* feed_override;
  hal_float_t* force_x;
  hal_float_t* force_y;
  hal_float_t* force_z;
  hal_s32_t* seq;
};

struct Stretch {
  double start_mm;
  double end_mm;
  double top_mm;
};

// The stock as the force model's cut geometry for a tool tip at z.
cncfnn::sim::CutGeometry geometry_at(const std::vector<Stretch>& stock, double z_mm, double diameter_mm) {
  std::vector<cncfnn::sim::CutSegment> segments;
  for (const Stretch& s : stock) {
    const double depth = s.top_mm - z_mm;
    if (depth > 0.0) segments.push_back({s.start_mm, s.end_mm, depth, depth, diameter_mm});
  }
  return cncfnn::sim::CutGeometry(std::move(segments));
}

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s NAME MATERIALS_YAML LOG START:END:TOP ...\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  std::vector<Stretch> stock;
  for (int i = 4; i < argc; ++i) {
    Stretch s{};
    if (std::sscanf(argv[i], "%lf:%lf:%lf", &s.start_mm, &s.end_mm, &s.top_mm) != 3 || !(s.end_mm > s.start_mm)) {
      std::fprintf(stderr, "linuxcnc_force_plant: bad stretch '%s' (START:END:TOP, END > START)\n", argv[i]);
      return 2;
    }
    stock.push_back(s);
  }
  const cncfnn::sim::MachineConfig machine =
      cncfnn::sim::default_scenario(cncfnn::sim::load_materials(argv[2])).machine;
  double max_depth = 0.0;
  for (const Stretch& s : stock) max_depth = std::max(max_depth, s.top_mm + 5.0);  // room for a tip below Z 0
  const cncfnn::sim::MillingForceModel model(machine.tool, machine.material, machine.milling_mode, max_depth,
                                             machine.axial_disks);
  const int teeth = machine.tool.teeth;
  std::FILE* log = std::fopen(argv[3], "w");
  if (log == nullptr) {
    std::perror(argv[3]);
    return 1;
  }

  const int id = hal_init(name.c_str());
  if (id < 0) {
    std::fprintf(stderr, "linuxcnc_force_plant: hal_init(%s) failed: %d\n", name.c_str(), id);
    return 1;
  }
  auto* s = static_cast<Slots*>(hal_malloc(sizeof(Slots)));
  int rc = s == nullptr ? -1 : 0;
  auto pin = [&](const char* p) { return name + "." + p; };
  if (rc == 0) rc |= hal_pin_float_new(pin("x-pos").c_str(), HAL_IN, &s->x_pos, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("z-pos").c_str(), HAL_IN, &s->z_pos, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("velocity").c_str(), HAL_IN, &s->velocity, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("spindle-rpm").c_str(), HAL_IN, &s->spindle_rpm, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("adaptive-feed").c_str(), HAL_IN, &s->adaptive_feed, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("feed-override").c_str(), HAL_IN, &s->feed_override, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("force-x").c_str(), HAL_OUT, &s->force_x, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("force-y").c_str(), HAL_OUT, &s->force_y, id);
  if (rc == 0) rc |= hal_pin_float_new(pin("force-z").c_str(), HAL_OUT, &s->force_z, id);
  if (rc == 0) rc |= hal_pin_s32_new(pin("seq").c_str(), HAL_OUT, &s->seq, id);
  if (rc == 0) rc = hal_ready(id);
  if (rc != 0) {
    std::fprintf(stderr, "linuxcnc_force_plant: creating the pins of '%s' failed: %d\n", name.c_str(), rc);
    hal_exit(id);
    return 1;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  // The log stays in memory until the end: a write that blocks would freeze
  // the force the daemon sees (one of 120 ms was seen with fflush per line).
  struct Row {
    double t_s, x_mm, z_mm, depth_mm, vel_mm_s, af_min, af, feed_override, peak_n;
  };
  std::vector<Row> rows;
  rows.reserve(200'000);  // 40 teeth/s: over an hour
  cncfnn::sim::Rng rng(7);
  constexpr double kNoiseN = 1.0;
  double z_built = std::nan("");
  cncfnn::sim::CutGeometry geometry;
  const double t0 = monotonic_s();
  double t_prev = t0;
  double t_logged = t0;
  double angle = 0.0;
  int tooth = 0;
  double peak = 0.0;
  double af_min = 1e9;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (!g_stop) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    const double t = monotonic_s();
    const double dt = t - t_prev;
    t_prev = t;
    const double x = *s->x_pos;
    const double z = *s->z_pos;
    const double vel = *s->velocity;
    const double rpm = *s->spindle_rpm;
    if (!(std::abs(z - z_built) < 1e-4)) {  // the tip moved in Z: the depths change
      geometry = geometry_at(stock, z, machine.tool.diameter_mm);
      z_built = z;
    }
    angle += 2.0 * std::numbers::pi * rpm / 60.0 * dt;
    const double feed_per_tooth = rpm > 1.0 ? std::max(0.0, vel) * 60.0 / (teeth * rpm) : 0.0;
    // A spindle that does not turn cuts nothing (the model's edge forces would not vanish).
    const cncfnn::sim::CuttingForce f =
        rpm > 1.0 ? model.force(angle, x, feed_per_tooth, geometry) : cncfnn::sim::CuttingForce{};
    *s->force_x = f.fx_n + kNoiseN * rng.normal();
    *s->force_y = f.fy_n + kNoiseN * rng.normal();
    *s->force_z = f.fz_n + kNoiseN * rng.normal();
    *s->seq = *s->seq + 1;
    peak = std::max(peak, std::hypot(f.fx_n, f.fy_n));
    af_min = std::min(af_min, static_cast<double>(*s->adaptive_feed));
    const int now_tooth = static_cast<int>(std::floor(angle * teeth / (2.0 * std::numbers::pi)));
    if (now_tooth != tooth || t - t_logged >= 0.025) {  // a tooth passed, or 25 ms with the spindle stopped
      tooth = now_tooth;
      t_logged = t;
      if (rows.size() < rows.capacity()) {
        rows.push_back({t - t0, x, z, geometry.at(x).axial_mm, vel, af_min, static_cast<double>(*s->adaptive_feed),
                        static_cast<double>(*s->feed_override), peak});
      }
      peak = 0.0;
      af_min = 1e9;
    }
  }
  hal_exit(id);
  for (const Row& r : rows) {
    std::fprintf(log, "%.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.2f\n", r.t_s, r.x_mm, r.z_mm, r.depth_mm, r.vel_mm_s,
                 r.af_min, r.af, r.feed_override, r.peak_n);
  }
  std::fclose(log);
  return 0;
}
