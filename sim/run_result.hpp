#pragma once
// What a closed-loop run produces: trace rows (one per trace period) and the
// summary figures a machining engineer compares controllers by.

#include <type_traits>
#include <cstdint>
#include <string>
#include <vector>

#include "core/feed_controller.hpp"
#include "core/safety_supervisor.hpp"

namespace cncfnn::sim {

/// One row of the CSV trace.
struct TraceRow {
  double t_s = 0.0;
  double x_mm = 0.0;                  ///< tool axis position
  double axial_depth_mm = 0.0;        ///< under the tool axis
  double radial_depth_mm = 0.0;
  double fx_n = 0.0;                  ///< measured (decoded) force, last sample of the period
  double fy_n = 0.0;
  double fz_n = 0.0;
  double controlled_force_n = 0.0;    ///< conditioned force the controller saw
  double reference_n = 0.0;
  double override_command_pct = 0.0;  ///< written to G012 (after supervisor, quantised)
  double override_applied_pct = 0.0;  ///< latched by the PMC
  double feed_mm_per_min = 0.0;       ///< actual path feed
  core::LearningPhase phase = core::LearningPhase::kFrozen;
  double cost = 0.0;                  ///< E of the learning signal
  std::uint32_t fault_flags = 0;      ///< AdDecodeFlag bits | kRunFlag* bits
  bool cutting = false;               ///< supervisor in entry, control or overload
  core::SupervisorMode supervisor_mode = core::SupervisorMode::kIdle;
};
static_assert(std::is_trivially_copyable_v<TraceRow>);

/// Run-level flag bits in TraceRow::fault_flags (above the A/D bits).
enum RunFlag : std::uint32_t {
  kRunFlagOverRange = 1u << 16,         ///< dynamometer range exceeded (ground truth)
  kRunFlagControllerFlags = 1u << 17,   ///< the controller raised any ControllerFlag
  kRunFlagSlewLimited = 1u << 18,       ///< the supervisor's slew limit acted
  kRunFlagClamped = 1u << 19,           ///< the supervisor's min/max clamp acted
  kRunFlagSupervisorEvent = 1u << 20,   ///< a supervisor event (overload, breakage, sensor fault) active
};

/// A change of axial depth along the path, and how the loop handled it.
struct DepthEvent {
  double x_mm = 0.0;             ///< where the depth changes
  double t_s = 0.0;              ///< when the cutter's leading edge reached it
  double depth_before_mm = 0.0;
  double depth_after_mm = 0.0;
  double overshoot_pct = 0.0;    ///< (peak - reference) / reference, >= 0
  double peak_force_n = 0.0;
  double settling_time_s = -1.0; ///< until the force stays in the band; -1: never
  double steady_state_error_pct = 0.0;  ///< mean (F - ref) / ref once settled (0 if never)
};

struct RunSummary {
  std::string scenario;
  std::string controller;
  std::uint64_t seed = 0;
  bool completed = false;             ///< path finished within the time limit
  double machining_time_s = -1.0;
  double simulated_time_s = 0.0;
  double wall_time_s = 0.0;
  double reference_n = 0.0;
  double peak_force_n = 0.0;          ///< conditioned, over the whole run
  double peak_raw_resultant_n = 0.0;  ///< sample level, cutting plane
  double mean_overshoot_pct = 0.0;    ///< over depth increases (entry included)
  double max_overshoot_pct = 0.0;
  double mean_settling_time_s = -1.0; ///< over events that settled
  std::uint64_t settled_samples = 0;  ///< controller samples in settled stretches (0: none settled)
  double steady_state_error_pct = 0.0;  ///< mean over settled stretches (only if settled_samples > 0)
  double steady_state_abs_error_pct = 0.0;
  double settled_max_abs_error_pct = -1.0;  ///< largest |F - ref| / ref once settled
  double learning_time_ebp_s = -1.0;  ///< first cut entry -> EBP reaches eps_ebp; -1: n/a
  double learning_time_sn_s = -1.0;   ///< first cut entry -> SN reaches eps_sn; -1: n/a
  std::uint64_t fault_periods = 0;    ///< loop periods with any A/D fault flag
  std::uint64_t supervisor_events = 0;  ///< rising edges of supervisor events (core/safety_supervisor.hpp)
  bool feed_hold = false;             ///< the supervisor held the feed at some point
  std::vector<DepthEvent> events;
};

}  // namespace cncfnn::sim
