#include "core/safety_supervisor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cncfnn::core {

namespace {

constexpr double kOverrideCeilingPct = OverrideShaper::kCeilingPct;  // FANUC G012 range

constexpr std::array<const char*, kSupervisorFlagCount> kFlagNames = {
    "overload",           "overload_feed_hold", "tool_breakage",   "sensor_stale",
    "sensor_not_finite",  "sensor_rail",        "sensor_wrong_channel", "sensor_flatline",
    "sensor_rate",        "sensor_other",       "fault_hold",      "fault_ramp",
    "fault_feed_hold",    "fault_recovered",    "learning_diverged", "controller_invalid",
    "clamped_min",        "clamped_max",        "slew_limited",    "suspect_hold",
};

void require(bool ok, const char* field, const char* rule) {
  if (!ok) {
    throw std::invalid_argument(std::string("safety supervisor config: ") + field + " " + rule);
  }
}

bool in_override_range(double pct) { return pct >= 0.0 && pct <= kOverrideCeilingPct; }

}  // namespace

const char* supervisor_flag_name(std::uint32_t flag) noexcept {
  if (!std::has_single_bit(flag)) return "";
  const auto index = static_cast<std::size_t>(std::countr_zero(flag));
  return index < kFlagNames.size() ? kFlagNames[index] : "";
}

const char* to_string(SupervisorMode mode) noexcept {
  switch (mode) {
    case SupervisorMode::kIdle: return "idle";
    case SupervisorMode::kAirCut: return "air_cut";
    case SupervisorMode::kEntry: return "entry";
    case SupervisorMode::kControl: return "control";
    case SupervisorMode::kOverload: return "overload";
    case SupervisorMode::kSensorFault: return "sensor_fault";
    case SupervisorMode::kFeedHold: return "feed_hold";
  }
  return "unknown";
}

SafetySupervisor::SafetySupervisor(const SafetySupervisorConfig& cfg) : cfg_(cfg) {
  require(in_override_range(cfg.override_min_pct), "override_min_pct", "must be in [0, 254]");
  require(in_override_range(cfg.override_max_pct), "override_max_pct", "must be in [0, 254]");
  require(cfg.override_min_pct <= cfg.override_max_pct, "override_min_pct",
          "must not exceed override_max_pct");
  require(in_override_range(cfg.idle_override_pct), "idle_override_pct", "must be in [0, 254]");
  require(in_override_range(cfg.entry_override_pct), "entry_override_pct", "must be in [0, 254]");
  require(cfg.entry_time_s >= 0.0, "entry_time_s", "must be >= 0");
  require(cfg.slew_up_pct_per_s > 0.0, "slew_up_pct_per_s", "must be > 0");
  require(cfg.slew_down_pct_per_s > 0.0, "slew_down_pct_per_s", "must be > 0");
  require(cfg.cut_off_force_n > 0.0, "cut_off_force_n", "must be > 0");
  require(cfg.cut_off_force_n < cfg.cut_on_force_n, "cut_off_force_n", "must be below cut_on_force_n");
  require(cfg.cut_debounce_s >= 0.0, "cut_debounce_s", "must be >= 0");
  require(cfg.overload_force_n > cfg.cut_on_force_n, "overload_force_n", "must exceed cut_on_force_n");
  require(cfg.overload_release_force_n > 0.0 && cfg.overload_release_force_n < cfg.overload_force_n,
          "overload_release_force_n", "must be in (0, overload_force_n)");
  require(cfg.overload_persist_s >= 0.0, "overload_persist_s", "must be >= 0");
  require(cfg.breakage_spike_ratio > 1.0, "breakage_spike_ratio", "must be > 1");
  require(cfg.breakage_collapse_ratio > 0.0 && cfg.breakage_collapse_ratio < 1.0,
          "breakage_collapse_ratio", "must be in (0, 1)");
  require(cfg.breakage_collapse_recover_ratio > cfg.breakage_collapse_ratio &&
              cfg.breakage_collapse_recover_ratio <= 1.0,
          "breakage_collapse_recover_ratio", "must be in (breakage_collapse_ratio, 1]");
  require(cfg.breakage_min_teeth >= 1, "breakage_min_teeth", "must be >= 1");
  require(cfg.tooth_peak_smoothing > 0.0 && cfg.tooth_peak_smoothing <= 1.0,
          "tooth_peak_smoothing", "must be in (0, 1]");
  require(cfg.stale_timeout_s >= 0.0, "stale_timeout_s", "must be >= 0");
  require(cfg.flatline_band_n >= 0.0, "flatline_band_n", "must be >= 0");
  require(cfg.flatline_time_s > 0.0, "flatline_time_s", "must be > 0");
  require(cfg.max_force_rate_n_per_s > 0.0, "max_force_rate_n_per_s", "must be > 0");
  require(cfg.fault_hold_s >= 0.0, "fault_hold_s", "must be >= 0");
  require(cfg.fault_ramp_pct_per_s > 0.0, "fault_ramp_pct_per_s", "must be > 0");
  require(cfg.fault_feed_hold_s >= cfg.fault_hold_s, "fault_feed_hold_s", "must be >= fault_hold_s");
  require(cfg.fault_recover_s >= 0.0, "fault_recover_s", "must be >= 0");
  require(cfg.diverge_cost_limit > 0.0, "diverge_cost_limit", "must be > 0");
  require(cfg.diverge_time_s > 0.0, "diverge_time_s", "must be > 0");
  require(cfg.diverge_rejects_limit >= 1, "diverge_rejects_limit", "must be >= 1");
  limits_ = {cfg.override_min_pct, cfg.override_max_pct, cfg.slew_up_pct_per_s, cfg.slew_down_pct_per_s};
  reset();
}

bool SafetySupervisor::set_override_range(double min_pct, double max_pct) noexcept {
  if (!std::isfinite(min_pct) || !std::isfinite(max_pct) || min_pct < cfg_.override_min_pct ||
      max_pct > cfg_.override_max_pct || min_pct > max_pct) {
    return false;
  }
  limits_.min_pct = min_pct;
  limits_.max_pct = max_pct;
  return true;
}

void SafetySupervisor::reset() noexcept {
  in_ = SupervisorInput{};
  assessment_ = SupervisorAssessment{};
  flags_ = kSupFlagNone;
  prev_flags_ = kSupFlagNone;
  shaper_.reset(cfg_.idle_override_pct);
  clear_cycle_latches();
  have_prev_raw_ = false;
  prev_raw_n_ = 0.0;
  stale_s_ = 0.0;
  flat_s_ = 0.0;
  fault_ = false;
  fault_s_ = 0.0;
  good_s_ = 0.0;
  fault_causes_ = kSupFlagNone;
  cost_high_s_ = 0.0;
  reject_window_s_ = 0.0;
  rejects_in_window_ = 0;
  pending_reset_ = false;
}

std::uint64_t SafetySupervisor::event_count(std::uint32_t flag) const noexcept {
  if (!std::has_single_bit(flag)) return 0;
  const auto index = static_cast<std::size_t>(std::countr_zero(flag));
  return index < event_counts_.size() ? event_counts_[index] : 0;
}

void SafetySupervisor::clear_cycle_latches() noexcept {
  latched_hold_ = false;
  latched_flags_ = kSupFlagNone;
  overloaded_ = false;
  overload_s_ = 0.0;
  cutting_ = false;
  cut_candidate_s_ = 0.0;
  in_cut_s_ = 0.0;
  tooth_mean_n_ = 0.0;
  teeth_seen_ = 0;
  collapse_pending_ = false;
}

std::uint32_t SafetySupervisor::check_sensor(const SupervisorInput& in) noexcept {
  const double dt = in.dt_s;
  std::uint32_t bad = kSupFlagNone;
  if ((in.sensor_causes & kSensorCauseNotFinite) != 0 || !std::isfinite(in.force_n) ||
      !std::isfinite(in.raw_force_n) || !std::isfinite(in.raw_spread_n)) {
    bad |= kSupFlagSensorNotFinite;
  }
  if ((in.sensor_causes & kSensorCauseRail) != 0) bad |= kSupFlagSensorRail;
  if ((in.sensor_causes & kSensorCauseWrongChannel) != 0) bad |= kSupFlagSensorWrongChannel;
  if ((in.sensor_causes & kSensorCauseOther) != 0) bad |= kSupFlagSensorOther;

  const bool stale = !in.fresh || (in.sensor_causes & kSensorCauseStale) != 0;
  if (stale) {
    stale_s_ += dt;
    if (stale_s_ > cfg_.stale_timeout_s) {
      bad |= kSupFlagSensorStale;
    } else {
      flags_ |= kSupFlagSuspectHold;
    }
  } else {
    stale_s_ = 0.0;
  }

  if (!stale && (bad & kSupFlagSensorNotFinite) == 0) {
    // A live charge amplifier always shows noise; a dead-flat signal is a
    // broken cable or a stuck converter.
    if (cfg_.flatline_band_n > 0.0 && in.raw_spread_n < cfg_.flatline_band_n) {
      flat_s_ += dt;
      if (flat_s_ >= cfg_.flatline_time_s) {
        bad |= kSupFlagSensorFlatline;
      } else {
        flags_ |= kSupFlagSuspectHold;  // never raise on a signal that may be dead
      }
    } else {
      flat_s_ = 0.0;
    }
    if (have_prev_raw_ && dt > 0.0 &&
        std::abs(in.raw_force_n - prev_raw_n_) > cfg_.max_force_rate_n_per_s * dt) {
      bad |= kSupFlagSensorRate;
    }
    prev_raw_n_ = in.raw_force_n;
    have_prev_raw_ = true;
  }
  return bad;
}

void SafetySupervisor::update_cut_state(const SupervisorInput& in) noexcept {
  const bool want = cutting_ ? in.force_n > cfg_.cut_off_force_n : in.force_n > cfg_.cut_on_force_n;
  if (want != cutting_) {
    cut_candidate_s_ += in.dt_s;
    if (cut_candidate_s_ >= cfg_.cut_debounce_s) {
      cutting_ = want;
      cut_candidate_s_ = 0.0;
      in_cut_s_ = 0.0;
      tooth_mean_n_ = 0.0;
      teeth_seen_ = 0;
      collapse_pending_ = false;
    }
  } else {
    cut_candidate_s_ = 0.0;
  }
  if (cutting_) in_cut_s_ += in.dt_s;
}

void SafetySupervisor::update_breakage(const SupervisorInput& in) noexcept {
  if (!in.tooth_peak_valid || !std::isfinite(in.tooth_peak_n)) return;
  const double peak = in.tooth_peak_n;
  if (teeth_seen_ >= cfg_.breakage_min_teeth && tooth_mean_n_ > 0.0) {
    if (collapse_pending_) {
      collapse_pending_ = false;
      if (peak >= cfg_.breakage_collapse_recover_ratio * tooth_mean_n_) {
        latched_hold_ = true;
        latched_flags_ |= kSupFlagToolBreakage;
        return;
      }
    }
    if (peak > cfg_.breakage_spike_ratio * tooth_mean_n_) {
      latched_hold_ = true;
      latched_flags_ |= kSupFlagToolBreakage;
      return;
    }
    if (peak < cfg_.breakage_collapse_ratio * tooth_mean_n_) {
      // Decide on the next tooth; keep the low peak out of the mean.
      collapse_pending_ = true;
      return;
    }
  }
  tooth_mean_n_ = teeth_seen_ == 0 ? peak
                                   : tooth_mean_n_ + cfg_.tooth_peak_smoothing * (peak - tooth_mean_n_);
  ++teeth_seen_;
}

SupervisorAssessment SafetySupervisor::assess(const SupervisorInput& in_raw) noexcept {
  in_ = in_raw;
  if (!(in_.dt_s >= 0.0) || !std::isfinite(in_.dt_s)) in_.dt_s = 0.0;
  const double dt = in_.dt_s;
  flags_ = kSupFlagNone;
  const SupervisorMode prev_mode = assessment_.mode;
  assessment_ = SupervisorAssessment{};

  // Sensor faults first: nothing else may trust the force while they last.
  const std::uint32_t bad = check_sensor(in_);
  if (bad != kSupFlagNone) {
    if (!fault_) {
      fault_ = true;
      fault_s_ = 0.0;
    }
    good_s_ = 0.0;
    fault_causes_ |= bad;
    fault_s_ += dt;
  } else if (fault_) {
    // Only a cycle with fresh, plausible data counts towards recovery: a
    // cycle without a frame proves nothing (and must not pause the ramp).
    if ((flags_ & kSupFlagSuspectHold) == 0) good_s_ += dt;
    if (good_s_ >= cfg_.fault_recover_s) {
      fault_ = false;
      fault_causes_ = kSupFlagNone;
      good_s_ = 0.0;
      flags_ |= kSupFlagFaultRecovered;
    }
  }
  flags_ |= fault_causes_;

  if (!in_.cycle_running) clear_cycle_latches();

  const bool usable = !fault_ && (flags_ & kSupFlagSuspectHold) == 0;
  if (usable && in_.cycle_running) {
    update_cut_state(in_);
    if (in_.force_n > cfg_.overload_force_n) {
      overloaded_ = true;
    } else if (overloaded_ && in_.force_n < cfg_.overload_release_force_n) {
      overloaded_ = false;
      overload_s_ = 0.0;
    }
    if (overloaded_) {
      overload_s_ += dt;
      if (overload_s_ >= cfg_.overload_persist_s &&
          cfg_.overload_reaction == OverloadReaction::kFeedHold) {
        latched_hold_ = true;
        latched_flags_ |= kSupFlagOverloadFeedHold;
      }
    }
    if (cutting_ && !overloaded_ && in_cut_s_ >= cfg_.entry_time_s) update_breakage(in_);
  }
  if (overloaded_) flags_ |= kSupFlagOverload;
  flags_ |= latched_flags_;

  SupervisorMode mode;
  if (fault_) {
    mode = SupervisorMode::kSensorFault;
  } else if (latched_hold_) {
    mode = SupervisorMode::kFeedHold;
  } else if (overloaded_) {
    mode = SupervisorMode::kOverload;
  } else if (!in_.cycle_running) {
    mode = SupervisorMode::kIdle;
  } else if (!cutting_) {
    mode = SupervisorMode::kAirCut;
  } else if (in_cut_s_ < cfg_.entry_time_s) {
    mode = SupervisorMode::kEntry;
  } else {
    mode = SupervisorMode::kControl;
  }
  assessment_.mode = mode;
  assessment_.run_controller = mode == SupervisorMode::kControl && usable;
  assessment_.learning_allowed = assessment_.run_controller;
  if (mode == SupervisorMode::kControl && (prev_mode != SupervisorMode::kControl || pending_reset_)) {
    assessment_.reset_controller = true;
    assessment_.reset_override_pct = shaper_.value();
    pending_reset_ = false;
  }
  return assessment_;
}

void SafetySupervisor::shape(double target_pct, bool clamp) noexcept {
  const OverrideShaping s = shaper_.toward(target_pct, in_.dt_s, limits_, clamp);
  if (s.clamped_min) flags_ |= kSupFlagClampedMin;
  if (s.clamped_max) flags_ |= kSupFlagClampedMax;
  if (s.slew_limited) flags_ |= kSupFlagSlewLimited;
}

void SafetySupervisor::update_divergence(const FeedControlOutput& ctrl) noexcept {
  bool diverged = !std::isfinite(ctrl.override_pct) || !std::isfinite(ctrl.cost);
  if (assessment_.learning_allowed) {
    cost_high_s_ = ctrl.cost > cfg_.diverge_cost_limit ? cost_high_s_ + in_.dt_s : 0.0;
    if (cost_high_s_ >= cfg_.diverge_time_s) diverged = true;
    reject_window_s_ += in_.dt_s;
    // Only rejected (NaN/inf) updates count: the parameter guards acting
    // (kControllerFlagParamClamped) are the learner keeping itself in bounds.
    if ((ctrl.flags & kControllerFlagUpdateRejected) != 0) {
      ++rejects_in_window_;
    }
    if (rejects_in_window_ >= cfg_.diverge_rejects_limit) diverged = true;
    if (reject_window_s_ >= cfg_.diverge_time_s) {
      reject_window_s_ = 0.0;
      rejects_in_window_ = 0;
    }
  }
  if (diverged) {
    flags_ |= kSupFlagLearningDiverged;
    cost_high_s_ = 0.0;
    reject_window_s_ = 0.0;
    rejects_in_window_ = 0;
    pending_reset_ = true;  // the reverted model starts bumpless next cycle
  }
}

SupervisorCommand SafetySupervisor::command(const FeedControlOutput& ctrl) noexcept {
  SupervisorCommand out;
  const double dt = in_.dt_s;
  switch (assessment_.mode) {
    case SupervisorMode::kIdle:
    case SupervisorMode::kAirCut:
      shape(cfg_.idle_override_pct, false);
      break;
    case SupervisorMode::kEntry:
      shape(cfg_.entry_override_pct, false);
      break;
    case SupervisorMode::kControl:
      if (!assessment_.run_controller) break;  // stale within timeout: hold
      update_divergence(ctrl);
      if (!std::isfinite(ctrl.override_pct)) {
        flags_ |= kSupFlagControllerInvalid;  // hold the last good command
        break;
      }
      shape(ctrl.override_pct, true);
      break;
    case SupervisorMode::kOverload:
      shaper_.set(std::min(shaper_.value(), cfg_.override_min_pct));  // at once, no slew
      break;
    case SupervisorMode::kFeedHold:
      shaper_.set(std::min(shaper_.value(), cfg_.override_min_pct));
      out.feed_hold = true;
      break;
    case SupervisorMode::kSensorFault:
      // Never raise; hold first (a glitch must not shake the cut), then ramp
      // to the floor, then stop the feed.
      if (good_s_ > 0.0 || fault_s_ < cfg_.fault_hold_s) {
        flags_ |= kSupFlagFaultHold;
      } else {
        flags_ |= kSupFlagFaultRamp;
        if (shaper_.value() > cfg_.override_min_pct) {
          shaper_.set(std::max(cfg_.override_min_pct, shaper_.value() - cfg_.fault_ramp_pct_per_s * dt));
        }
      }
      if (fault_s_ >= cfg_.fault_feed_hold_s) {
        flags_ |= kSupFlagFaultFeedHold;
        out.feed_hold = true;
      }
      break;
  }

  shaper_.set(std::clamp(shaper_.value(), 0.0, kOverrideCeilingPct));
  out.override_unquantised_pct = shaper_.value();
  out.override_pct = shaper_.quantised();
  out.revert_model = (flags_ & kSupFlagLearningDiverged) != 0;
  out.mode = assessment_.mode;
  out.flags = flags_;
  out.new_events = flags_ & ~prev_flags_ & kSupervisorEventMask;
  for (std::uint32_t bits = out.new_events; bits != 0; bits &= bits - 1) {
    ++event_counts_[static_cast<std::size_t>(std::countr_zero(bits))];
  }
  prev_flags_ = flags_;
  return out;
}

}  // namespace cncfnn::core
