#include "control/control_cycle_schema.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cncfnn::control {

namespace {

using config::ConfigNode;
using config::field;
using config::Range;
using config::section;
using config::SchemaVisitor;

constexpr double kBig = 1e9;
const Range kPct = Range::closed(0.0, 254.0);      // the FANUC override register
const Range kTime = Range::closed(0.0, 3600.0);
const Range kForce = Range::open_closed(0.0, 100'000.0);
const Range kRate = Range::open_closed(0.0, 1e6);

// Reports at the deepest of `sections` present in the file, with the rest of
// the path in the message (a rule about a key the file does not set).
void fail_path(ConfigNode root, std::initializer_list<std::string_view> sections, const std::string& key,
               const std::string& message) {
  ConfigNode n = root;
  std::string rest;
  for (std::string_view s : sections) {
    if (rest.empty() && n.has(s)) {
      n = n.child(s);
    } else {
      rest += std::string(s) + ".";
    }
  }
  n.fail(rest + key, message);
}

bool file_has(ConfigNode root, std::initializer_list<std::string_view> path) {
  ConfigNode n = root;
  std::size_t i = 0;
  for (std::string_view s : path) {
    if (!n.has(s)) return false;
    if (++i < path.size()) n = n.child(s);
  }
  return true;
}

void learning_schema(SchemaVisitor& v, core::CombinedLearningConfig& l) {
  field(v, {"cost", "", "what EBP minimises (quartic: the paper's eq. 10)"}, l.cost,
        {{"quadratic", core::CostKind::kQuadratic}, {"quartic", core::CostKind::kQuartic}});
  field(v, {"rate_mode", "", "optimal: rates so that B = step_fraction; fixed: the eta_* below"}, l.rate_mode,
        {{"optimal", core::RateMode::kOptimal}, {"fixed", core::RateMode::kFixed}});
  const Range eta = Range::closed(0.0, 10.0);
  field(v, {"eta_wa", "", "fixed rate of the input gains"}, l.eta_wa, eta);
  field(v, {"eta_centre", "", "fixed rate of the term centres"}, l.eta_centre, eta);
  field(v, {"eta_sigma", "", "fixed rate of the term widths"}, l.eta_sigma, eta);
  field(v, {"eta_wf", "", "fixed rate of the output gain"}, l.eta_wf, eta);
  field(v, {"eta_w23", "", "fixed rate of the fnn5 component weights (0 freezes them)"}, l.eta_w23, eta);
  const Range weight = Range::closed(0.0, 100.0);
  field(v, {"weight_wa", "", "optimal mode: share of the step for the input gains"}, l.weight_wa, weight);
  field(v, {"weight_centre", "", "optimal mode: share for the centres"}, l.weight_centre, weight);
  field(v, {"weight_sigma", "", "optimal mode: share for the widths"}, l.weight_sigma, weight);
  field(v, {"weight_wf", "", "optimal mode: share for the output gain"}, l.weight_wf, weight);
  field(v, {"weight_w23", "", "optimal mode: share for the fnn5 component weights"}, l.weight_w23, weight);
  field(v, {"step_fraction", "", "B per update, 1 = one-step optimum (docs/zhou-fnn.md: 0.01 measured)"},
        l.step_fraction, Range::open(0.0, 2.0));
  field(v, {"max_step_fraction", "", "cap of B on every update (< 2: stable)"}, l.max_step_fraction,
        Range::open(0.0, 2.0));
  field(v, {"eps_ebp", "", "EBP -> SN when the filtered cost is below this"}, l.eps_ebp, Range::open_closed(0.0, 1e6));
  field(v, {"eps_sn", "", "SN -> converged below this (< eps_ebp)"}, l.eps_sn, Range::open_closed(0.0, 1e6));
  field(v, {"back_to_ebp_factor", "", "back to EBP above factor x eps_ebp"}, l.back_to_ebp_factor,
        Range::closed(1.0, 1e6));
  field(v, {"resume_sn_factor", "", "converged -> SN above factor x eps_sn"}, l.resume_sn_factor,
        Range::closed(1.0, 1e6));
  field(v, {"cost_filter", "", "E_f += cost_filter (E - E_f); 1 = unfiltered"}, l.cost_filter,
        Range::open_closed(0.0, 1.0));
  field(v, {"forgetting", "", "RLS forgetting factor lambda"}, l.forgetting, Range::closed(0.5, 1.0));
  field(v, {"initial_covariance", "", "RLS Q_0 = q0 I"}, l.initial_covariance, Range::open_closed(0.0, kBig));
  field(v, {"max_covariance_trace", "", "RLS wind-up guard"}, l.max_covariance_trace, Range::open_closed(0.0, 1e12));
  field(v, {"min_sigma", "", "smallest term width (universe units)"}, l.min_sigma, Range::open_closed(0.0, 6.0));
  field(v, {"min_centre_gap", "", "smallest gap of neighbouring centres (universe units)"}, l.min_centre_gap,
        Range::closed(0.0, 2.0));
  field(v, {"gain_ratio_min", "", "wa, wf stay above this x their nominal value"}, l.gain_ratio_min,
        Range::open_closed(0.0, 1.0));
  field(v, {"gain_ratio_max", "", "wa, wf stay below this x their nominal value"}, l.gain_ratio_max,
        Range::closed(1.0, 1e6));
  field(v, {"consequent_limit", "", "|We| bound (the universe is 6)"}, l.consequent_limit,
        Range::open_closed(0.0, 100.0));
  field(v, {"consequent_trust_region", "", "|We - Table 1| bound (one label = 2)"}, l.consequent_trust_region,
        Range::closed(0.0, kBig));
  field(v, {"centre_trust_region", "", "|C - C_ref| bound"}, l.centre_trust_region, Range::closed(0.0, kBig));
  field(v, {"width_ratio_min", "", "sigma >= this x its initial width"}, l.width_ratio_min, Range::closed(0.0, 1.0));
  field(v, {"width_ratio_max", "", "sigma <= this x its initial width"}, l.width_ratio_max, Range::closed(1.0, kBig));
}

}  // namespace

void fail_at_key(ConfigNode& n, const std::string& problem, const std::string& prefix) {
  std::string rest = problem;
  if (!prefix.empty() && rest.rfind(prefix, 0) == 0) rest = rest.substr(prefix.size());
  const auto eq = rest.find(" = ");
  const auto colon = rest.find(": ", eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos) {
    n.fail("", problem);
    return;
  }
  n.fail(rest.substr(0, eq), rest.substr(colon + 2));
}

void conditioning_schema(SchemaVisitor& v, ConditioningSettings& c) {
  field(v, {"mode", "", "raw samples -> controlled force"}, c.mode,
        {{"tooth_peak", core::ConditioningMode::kToothPeak},
         {"tooth_mean", core::ConditioningMode::kToothMean},
         {"lowpass", core::ConditioningMode::kLowPass}});
  field(v, {"spindle_rpm", "rpm", "with teeth: the tooth period; must match the machine"}, c.spindle_rpm,
        Range::open_closed(0.0, 100'000.0));
  field(v, {"teeth", "", "cutter teeth"}, c.teeth, 1, 64);
  field(v, {"lowpass_cutoff_hz", "Hz", "lowpass mode only"}, c.lowpass_cutoff_hz, Range::open_closed(0.0, 10'000.0));
}

void fnn_schema(SchemaVisitor& v, core::FnnFeedControllerConfig& c) {
  field(v, {"tnorm", "", "rule firing: min or product of the memberships"}, c.tnorm,
        {{"min", core::TNorm::kMin}, {"product", core::TNorm::kProduct}});
  std::array<int, 2> kinds{static_cast<int>(c.membership[0]), static_cast<int>(c.membership[1])};
  static constexpr std::array<std::string_view, 2> kKinds{"gaussian", "fnn5"};  // MembershipKind order
  v.choices({"membership", "", "term shape; fnn5: Lee-Teng terms, 9 small Gaussians each"}, kinds, kKinds,
            "one per input: e, ec");
  for (int i = 0; i < 2; ++i) c.membership.set(i, static_cast<core::MembershipKind>(kinds[static_cast<std::size_t>(i)]));
  field(v, {"error_range_n", "N", "|e| at the universe edge"}, c.error_range_n, Range::open_closed(0.0, 1e6));
  field(v, {"error_rate_range_n_per_s", "N/s", "|ec| at the universe edge (error_range / this ~ loop delay)"},
        c.error_rate_range_n_per_s, Range::open_closed(0.0, 1e9));
  field(v, {"error_rate_filter_s", "s", "low-pass of the force that ec is taken from (0: raw)"},
        c.error_rate_filter_s, Range::closed(0.0, 10.0));
  field(v, {"output_gain_pct", "%", "wf: override change per universe unit per step"}, c.output_gain_pct,
        Range::open_closed(0.0, 100.0));
  field(v, {"error_wall_pct", "%", "|e| beyond this % of the reference is amplified (the error wall)"},
        c.error_wall_pct, Range::closed(0.0, 100.0));
  field(v, {"error_wall_gain", "", "extra slope of e beyond the wall (0: off; docs/adaptation.md)"},
        c.error_wall_gain, Range::closed(0.0, 1000.0));
  field(v, {"feedback_error_gain_pct_per_n", "%/N", "K_e of the learning error"}, c.feedback_error_gain_pct_per_n,
        Range::open_closed(0.0, 100.0));
  field(v, {"reference_time_constant_s", "s", "T_ref of the reference response"}, c.reference_time_constant_s,
        Range::closed(0.0, 10.0));
  field(v, {"learning_delay_steps", "steps", "credit delay (about the dead time)"}, c.learning_delay_steps, 0,
        core::kMaxLearningDelay);
  field(v, {"override_max_pct", "%", "request ceiling (the supervisor clamps again)"}, c.override_max_pct,
        Range::open_closed(0.0, 254.0));
  field(v, {"windup_tolerance_pct", "%", "own command kept while |command - applied| <= this"},
        c.windup_tolerance_pct, Range::open_closed(0.0, 50.0));
  section(v, "learning", "combined EBP + SN learning (docs/zhou-fnn.md)",
          [&] { learning_schema(v, c.learning_config); });
  field(v, {"gain_scheduling", "", "true: output x g0 / g_hat, g_hat from gain_source (docs/adaptation.md)"},
        c.gain_scheduling);
  field(v, {"reference_gain_n_per_pct", "N/%", "g0: process gain the scaling is tuned for"},
        c.reference_gain_n_per_pct, Range::open_closed(0.0, 1e4));
  field(v, {"gain_scale_min", "", "lower bound of g0 / g_hat"}, c.gain_scale_min, Range::open_closed(0.0, 1.0));
  field(v, {"gain_scale_max", "", "upper bound of g0 / g_hat"}, c.gain_scale_max, Range::closed(1.0, 100.0));
  field(v, {"gain_scale_rate_per_s", "1/s", "|d ln(scale)/dt| at most"}, c.gain_scale_rate_per_s,
        Range::open_closed(0.0, 1e3));
  field(v, {"gain_source", "", "g_hat: identifier (online RLS) or secant (x ref / override)"}, c.gain_source,
        {{"identifier", core::GainSource::kIdentifier}, {"secant", core::GainSource::kSecant}});
  field(v, {"secant_exponent", "", "x of F ~ override^x (gain_source: secant)"}, c.secant_exponent,
        Range::open_closed(0.0, 10.0));
  field(v, {"secant_time_constant_s", "s", "low-pass of the applied override (gain_source: secant)"},
        c.secant_time_constant_s, Range::open_closed(0.0, 100.0));
  section(v, "identifier", "online process gain identifier (gain_source: identifier)", [&] {
    auto& id = c.identifier;
    field(v, {"prior_gain_n_per_pct", "N/%", "start of the estimate"}, id.prior_gain_n_per_pct,
          Range::open_closed(0.0, 1e4));
    field(v, {"delay_steps", "steps", "dead time + PMC scan in controller steps"}, id.delay_steps, 0,
          core::kMaxProcessDelaySteps);
    field(v, {"lag_time_constant_s", "s", "drive lag model on the override"}, id.lag_time_constant_s,
          Range::closed(0.0, 10.0));
    field(v, {"memory_s", "s", "forgetting time constant"}, id.memory_s, Range::open_closed(0.0, 1e6));
  });
}

void mpc_schema(SchemaVisitor& v, core::MpcForceControllerConfig& c) {
  field(v, {"horizon_steps", "steps", "P: predicted force steps past the delay"}, c.horizon_steps, 1,
        core::kMpcMaxHorizon);
  field(v, {"control_moves", "", "M: free override moves, held after (<= horizon_steps)"}, c.control_moves, 1,
        core::kMpcMaxMoves);
  field(v, {"move_weight", "", "lambda: weight of (override step)^2 against (force error / gain)^2, both in %^2"},
        c.move_weight, Range::closed(0.0, 1e6));
  field(v, {"drive_lag_s", "s", "machine model: feed-drive first-order lag (0: none)"}, c.drive_lag_s,
        Range::closed(0.0, 10.0));
  field(v, {"delay_steps", "steps", "machine model: applied override -> force (the start if estimate_delay)"},
        c.delay_steps, 0, core::kMaxProcessDelaySteps);
  field(v, {"estimate_delay", "", "the identifier chooses the delay online from its bank (1-10 steps)"},
        c.estimate_delay);
  field(v, {"disturbance_time_constant_s", "s", "low pass of the offset F - g x(k - d) (0: none)"},
        c.disturbance_time_constant_s, Range::closed(0.0, 10.0));
  field(v, {"prior_gain_n_per_pct", "N/%", "process gain until the identifier is valid"}, c.prior_gain_n_per_pct,
        Range::open_closed(0.0, 1000.0));
  field(v, {"identify", "", "identify the gain online (false: the prior throughout)"}, c.identify);
  field(v, {"gain_floor_ratio", "", "gain in use >= this x prior (closed-loop estimates run low; 0: two-sided)"},
        c.gain_floor_ratio, Range::closed(0.0, 1.0));
  field(v, {"identifier_memory_s", "s", "forgetting time constant of the gain identifier"}, c.identifier.memory_s,
        Range::open_closed(0.0, 3600.0));
  field(v, {"identifier_highpass_s", "s", "identifier: both signals minus their running mean over this (0: off)"},
        c.identifier.highpass_time_constant_s, Range::closed(0.0, 3600.0));
}

void controller_schema(SchemaVisitor& v, ControllerSettings& c) {
  field(v, {"type", "", "pi_gpm: simulator only"}, c.kind,
        {{"fnn", ControllerKind::kFnn},
         {"fuzzy", ControllerKind::kFuzzy},
         {"pi", ControllerKind::kPi},
         {"constant", ControllerKind::kConstant},
         {"pi_gpm", ControllerKind::kPiGpm},
         {"mpc", ControllerKind::kMpc}});
  field(v, {"reference_n", "N", "force reference"}, c.reference_n, Range::open_closed(0.0, 20'000.0));
  field(v, {"period_us", "us", "controller step (one PMC scan); a multiple of loop.period_us"}, c.period_us, 100,
        1'000'000);
  field(v, {"checkpoint_period_s", "s", "healthy learning this long -> \"last good model\""}, c.checkpoint_period_s,
        Range::open_closed(0.0, 3600.0));
  section(v, "fnn", "fnn and fuzzy (fuzzy: learning off)", [&] { fnn_schema(v, c.fnn); });
  section(v, "pi", "fixed-gain PI; clamped to supervisor.override_min/max_pct", [&] {
    field(v, {"tuning", "", "fixed: kp, ki; margins: from the plant_* model and the margins"}, c.pi_margins.enabled,
          {{"fixed", false}, {"margins", true}});
    field(v, {"kp_pct_per_n", "%/N", "proportional gain (tuning: fixed)"}, c.pi.kp_pct_per_n, Range::closed(0.0, 100.0));
    field(v, {"ki_pct_per_n_s", "%/(N s)", "integral gain (tuning: fixed)"}, c.pi.ki_pct_per_n_s,
          Range::closed(0.0, 10'000.0));
    field(v, {"windup_tolerance_pct", "%", "own command kept while |command - applied| <= this"},
          c.pi.windup_tolerance_pct, Range::open_closed(0.0, 100.0));
    field(v, {"plant_gain_n_per_pct", "N/%", "tuning: margins: FOPDT gain override -> force"}, c.pi_margins.plant.gain,
          Range::closed(0.0, 1e6));
    field(v, {"plant_time_constant_s", "s", "tuning: margins: FOPDT time constant"},
          c.pi_margins.plant.time_constant_s, Range::closed(0.0, 1e6));
    field(v, {"plant_dead_time_s", "s", "tuning: margins: FOPDT dead time"}, c.pi_margins.plant.dead_time_s,
          Range::closed(0.0, 100.0));
    field(v, {"gain_margin", "", "Am (tuning: margins and pi_gpm)"}, c.pi_margins.spec.gain_margin,
          Range::open_closed(1.0, 20.0));
    field(v, {"phase_margin_deg", "deg", "phi_m (tuning: margins and pi_gpm)"}, c.pi_margins.spec.phase_margin_deg,
          Range::open(0.0, 90.0));
  });
  section(v, "mpc", "model-predictive force control, gain identified online (docs/mpc-peer.md); "
          "its box is the supervisor's FMIN..FMAX and slew", [&] { mpc_schema(v, c.mpc); });
  section(v, "constant", "the baseline: programmed feed", [&] {
    field(v, {"override_pct", "%", "the override it holds"}, c.constant.override_pct, kPct);
  });
}

void supervisor_schema(SchemaVisitor& v, core::SafetySupervisorConfig& c) {
  field(v, {"override_min_pct", "%", "FMIN"}, c.override_min_pct, kPct);
  field(v, {"override_max_pct", "%", "FMAX"}, c.override_max_pct, kPct);
  field(v, {"idle_override_pct", "%", "FIDL: air cut and no program"}, c.idle_override_pct, kPct);
  field(v, {"entry_override_pct", "%", "FENT: first entry_time_s of each cut"}, c.entry_override_pct, kPct);
  field(v, {"entry_time_s", "s", "FENT duration"}, c.entry_time_s, kTime);
  field(v, {"slew_up_pct_per_s", "%/s", "override rise limit"}, c.slew_up_pct_per_s, kRate);
  field(v, {"slew_down_pct_per_s", "%/s", "override fall limit (fast: a lower feed is the safe side)"},
        c.slew_down_pct_per_s, kRate);
  field(v, {"cut_on_force_n", "N", "conditioned force above which the tool is cutting"}, c.cut_on_force_n, kForce);
  field(v, {"cut_off_force_n", "N", "below this it is not (< cut_on_force_n)"}, c.cut_off_force_n, kForce);
  field(v, {"cut_debounce_s", "s", "cut state change needs this long"}, c.cut_debounce_s, kTime);
  field(v, {"overload_force_n", "N", "OVLD: FMIN at once above this"}, c.overload_force_n, kForce);
  field(v, {"overload_release_force_n", "N", "overload ends below this"}, c.overload_release_force_n, kForce);
  field(v, {"overload_persist_s", "s", "overload this long -> the reaction"}, c.overload_persist_s, kTime);
  field(v, {"overload_reaction", "", "feed_hold or stay at FMIN"}, c.overload_reaction,
        {{"feed_hold", core::OverloadReaction::kFeedHold}, {"cut_only", core::OverloadReaction::kCutOnly}});
  field(v, {"breakage_spike_ratio", "", "tooth peak above this x its mean: breakage"}, c.breakage_spike_ratio,
        Range::open_closed(1.0, 100.0));
  field(v, {"breakage_collapse_ratio", "", "tooth peak below this x its mean: breakage"}, c.breakage_collapse_ratio,
        Range::open(0.0, 1.0));
  field(v, {"breakage_collapse_recover_ratio", "", "collapse ends above this x the mean"},
        c.breakage_collapse_recover_ratio, Range::open_closed(0.0, 1.0));
  field(v, {"breakage_min_teeth", "teeth", "history before the breakage checks start"}, c.breakage_min_teeth, 1,
        100'000);
  field(v, {"tooth_peak_smoothing", "", "EWMA weight of the newest tooth peak"}, c.tooth_peak_smoothing,
        Range::open_closed(0.0, 1.0));
  field(v, {"stale_timeout_s", "s", "no fresh force this long: sensor fault"}, c.stale_timeout_s, kTime);
  field(v, {"flatline_band_n", "N", "raw spread below this for flatline_time_s: fault; 0 = off"}, c.flatline_band_n,
        Range::closed(0.0, 10'000.0));
  field(v, {"flatline_time_s", "s", "see flatline_band_n"}, c.flatline_time_s, Range::open_closed(0.0, 3600.0));
  field(v, {"max_force_rate_n_per_s", "N/s", "faster raw change: sensor fault"}, c.max_force_rate_n_per_s,
        Range::open_closed(0.0, 1e12));
  field(v, {"fault_hold_s", "s", "sensor fault: hold the override this long"}, c.fault_hold_s, kTime);
  field(v, {"fault_ramp_pct_per_s", "%/s", "then ramp to FMIN"}, c.fault_ramp_pct_per_s, kRate);
  field(v, {"fault_feed_hold_s", "s", "fault this long: feed hold (>= fault_hold_s)"}, c.fault_feed_hold_s, kTime);
  field(v, {"fault_recover_s", "s", "good signal this long ends the fault"}, c.fault_recover_s, kTime);
  field(v, {"diverge_cost_limit", "", "learning cost above this for diverge_time_s: revert"}, c.diverge_cost_limit,
        Range::open_closed(0.0, kBig));
  field(v, {"diverge_time_s", "s", "see diverge_cost_limit"}, c.diverge_time_s, Range::open_closed(0.0, 3600.0));
  field(v, {"diverge_rejects_limit", "", "rejected updates within diverge_time_s: revert"}, c.diverge_rejects_limit,
        1, 1'000'000);
}

void shutdown_schema(SchemaVisitor& v, ShutdownSettings& c) {
  field(v, {"ramp_pct_per_s", "%/s", "override ramp on a stop signal"}, c.ramp_pct_per_s, Range::open_closed(0.0, 1e6));
  field(v, {"target_pct", "%", "ramp down to this override"}, c.target_pct, kPct);
  field(v, {"feed_hold", "", "then feed hold"}, c.feed_hold);
  field(v, {"timeout_s", "s", "bound of the whole stop (ramp + 0.5 s hold confirmation must fit)"}, c.timeout_s,
        Range::open_closed(0.0, 3600.0));
}

void cycle_schema(SchemaVisitor& v, ControlCycleConfig& c, const CycleSchemaOptions& options) {
  section(v, "loop", "", [&] {
    field(v, {"period_us", "us", "real-time loop period: one force block"}, c.loop_period_us, 100, 100'000);
  });
  section(v, "conditioning", "raw samples -> controlled force",
          [&] { conditioning_schema(v, c.conditioning); });
  section(v, "controller", "", [&] { controller_schema(v, c.controller); });
  section(v, "supervisor", "core::SafetySupervisor, Heidenhain AFC names in the docs",
          [&] { supervisor_schema(v, c.supervisor); });
  if (!options.simulator) section(v, "shutdown", "the safe stop (docs/daemon.md)", [&] { shutdown_schema(v, c.shutdown); });
}

void derive_cycle(ControlCycleConfig& c) {
  // One period, one clamp; learning follows the kind.
  ControllerSettings& k = c.controller;
  k.fnn.period_s = static_cast<double>(k.period_us) * 1e-6;
  k.fnn.learning = k.kind != ControllerKind::kFuzzy;
  k.pi.min_override_pct = c.supervisor.override_min_pct;
  k.pi.max_override_pct = c.supervisor.override_max_pct;
  k.mpc.period_s = k.fnn.period_s;
  k.mpc.min_override_pct = c.supervisor.override_min_pct;
  k.mpc.max_override_pct = c.supervisor.override_max_pct;
  k.mpc.slew_up_pct_per_s = c.supervisor.slew_up_pct_per_s;
  k.mpc.slew_down_pct_per_s = c.supervisor.slew_down_pct_per_s;
}

void finish_cycle(ConfigNode root, ControlCycleConfig& c, const CycleSchemaOptions& options) {
  ControllerSettings& k = c.controller;
  if (k.kind == ControllerKind::kPiGpm && !options.simulator) {
    fail_path(root, {"controller"}, "type",
              "pi_gpm is simulator only (it runs a step test on the simulated cut); in the daemon use type: pi "
              "with pi.tuning: margins and the plant_* model that step test found");
  }
  derive_cycle(c);

  // A rejected value reads back as its default: check the multiple only on valid ones.
  if (c.loop_period_us > 0 && k.period_us % c.loop_period_us != 0) {
    fail_path(root, {"controller"}, "period_us",
              "must be a multiple of loop.period_us (" + std::to_string(c.loop_period_us) + ")");
  }
  for (const std::string& p : k.fnn.problems()) {
    const std::string f = p.substr(0, p.find(' '));
    if (f == "period_s") continue;  // from period_us, checked above
    if (f.rfind("learning.", 0) == 0) {
      fail_path(root, {"controller", "fnn", "learning"}, f.substr(9), "rejected by the controller: " + p);
    } else {
      fail_path(root, {"controller", "fnn"}, f, "rejected by the controller: " + p);
    }
  }
  if (k.mpc.control_moves > k.mpc.horizon_steps) {
    fail_path(root, {"controller", "mpc"}, "control_moves",
              "must not exceed horizon_steps (" + std::to_string(k.mpc.horizon_steps) + ")");
  }
  if (k.kind == ControllerKind::kMpc) {
    try {
      k.mpc.validate();
    } catch (const std::invalid_argument& e) {
      // "MpcForceControllerConfig: FIELD = VALUE: must be ...": reported at FIELD's key.
      const std::string what = e.what();
      const auto from = what.find(": ") + 2, eq = what.find(" = ", from);
      std::string key = eq == std::string::npos ? "horizon_steps" : what.substr(from, eq - from);
      if (key == "memory_s") key = "identifier_memory_s";
      if (key == "highpass_time_constant_s") key = "identifier_highpass_s";
      fail_path(root, {"controller", "mpc"}, key, "rejected by the controller: " + what);
    }
  }
  if (k.pi_margins.enabled) {  // gains from an identified FOPDT model and gain/phase margins (Lee-Teng)
    const double file_kp = k.pi.kp_pct_per_n, file_ki = k.pi.ki_pct_per_n_s;  // as read (or defaults)
    if (!(k.pi_margins.plant.gain > 0.0) || !(k.pi_margins.plant.time_constant_s > 0.0)) {
      fail_path(root, {"controller", "pi"}, "tuning",
                "margins needs plant_gain_n_per_pct > 0 and plant_time_constant_s > 0 (the FOPDT model)");
    } else {
      try {
        const core::PiMarginTuning t = core::tune_pi_from_margins(k.pi_margins.plant, k.pi_margins.spec,
                                                                  k.fnn.period_s, core::PiFeedControllerConfig{});
        k.pi.kp_pct_per_n = t.config.kp_pct_per_n;
        k.pi.ki_pct_per_n_s = t.config.ki_pct_per_n_s;
        k.pi.tuned_from_margins = true;
        k.pi_margins.achieved = t.margins;
        // Given gains must be the computed ones (as --print-config writes them), else they would be ignored.
        const std::pair<const char*, std::pair<double, double>> gains[] = {
            {"kp_pct_per_n", {file_kp, t.config.kp_pct_per_n}}, {"ki_pct_per_n_s", {file_ki, t.config.ki_pct_per_n_s}}};
        for (const auto& [key, v] : gains) {
          if (file_has(root, {"controller", "pi", key}) && v.first != v.second) {
            fail_path(root, {"controller", "pi"}, key,
                      "is computed with tuning: margins (" + config::format_number(v.second) +
                          "); remove it or use tuning: fixed");
          }
        }
      } catch (const std::invalid_argument& e) {
        fail_path(root, {"controller", "pi"}, "gain_margin", e.what());
      }
    }
  }

  // Supervisor cross-field rules, reported at the key that breaks them.
  const core::SafetySupervisorConfig& s = c.supervisor;
  auto sup = [&](const char* key, const std::string& rule) { fail_path(root, {"supervisor"}, key, rule); };
  using config::format_number;
  if (s.override_min_pct > s.override_max_pct) {
    sup("override_min_pct", "must not exceed override_max_pct (" + format_number(s.override_max_pct) + ")");
  }
  if (s.cut_off_force_n >= s.cut_on_force_n) {
    sup("cut_off_force_n", "must be below cut_on_force_n (" + format_number(s.cut_on_force_n) + ")");
  }
  if (s.overload_force_n <= s.cut_on_force_n) {
    sup("overload_force_n", "must exceed cut_on_force_n (" + format_number(s.cut_on_force_n) + ")");
  }
  if (s.overload_release_force_n >= s.overload_force_n) {
    sup("overload_release_force_n", "must be below overload_force_n (" + format_number(s.overload_force_n) + ")");
  }
  if (s.breakage_collapse_recover_ratio <= s.breakage_collapse_ratio) {
    sup("breakage_collapse_recover_ratio",
        "must exceed breakage_collapse_ratio (" + format_number(s.breakage_collapse_ratio) + ")");
  }
  if (s.fault_feed_hold_s < s.fault_hold_s) {
    sup("fault_feed_hold_s", "must be >= fault_hold_s (" + format_number(s.fault_hold_s) + ")");
  }

  if (options.simulator) return;
  // The ramp from the highest override the supervisor allows, plus the wait
  // for the feed-hold confirmation, must fit in the stop bound: past it the
  // loop cuts to feed hold without the ramp.
  const ShutdownSettings& d = c.shutdown;
  const double span = std::max(0.0, s.override_max_pct - d.target_pct);
  const double ramp_s = span / d.ramp_pct_per_s;
  const double hold_s = d.feed_hold ? kShutdownHoldConfirmS : 0.0;
  if (ramp_s + hold_s > d.timeout_s) {
    fail_path(root, {"shutdown"}, "ramp_pct_per_s",
              "the stop ramp from supervisor.override_max_pct = " + format_number(s.override_max_pct) +
                  " to shutdown.target_pct = " + format_number(d.target_pct) + " takes " + format_number(ramp_s) +
                  " s" + (d.feed_hold ? " + " + format_number(hold_s) + " s feed-hold confirmation" : std::string()) +
                  ", more than shutdown.timeout_s = " + format_number(d.timeout_s) + " s; needs ramp_pct_per_s >= " +
                  format_number(std::ceil(10.0 * span / std::max(1e-9, d.timeout_s - hold_s)) / 10.0) +
                  " or a longer timeout_s");
  }
}

}  // namespace cncfnn::control
