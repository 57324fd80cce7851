#include "daemon/daemon_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "config/config_error.hpp"
#include "control/control_cycle_schema.hpp"
#include "core/fnn_model_text.hpp"
#include "sim/scenario.hpp"
#include "tests/daemon/effective_config.hpp"
#include "tests/support/config_text.hpp"

namespace cncfnn::daemon {
namespace {

using test::read_text;
using test::replace_once;


std::string shipped_config() { return test::effective_shipped_config(); }

std::string load_error(const std::string& text) {
  try {
    (void)load_daemon_config_from_string(text, "cncfnnd.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(DaemonConfig, ShippedExampleLoadsWithItsValues) {
  const DaemonConfig c = load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml");
  EXPECT_EQ(c.cycle.loop_period_us, 1000);
  EXPECT_EQ(c.rt.priority, 80);
  EXPECT_EQ(c.rt.cpu, 1);  // the one value the shipped file sets
  EXPECT_EQ(c.rt.prefault_stack_bytes, 256u * 1024u);
  EXPECT_EQ(c.hal.force_source, ForceBackend::kEmulated);
  EXPECT_EQ(c.hal.cnc, CncBackend::kSimFanuc);
  EXPECT_EQ(c.cycle.controller.kind, control::ControllerKind::kFnn);
  EXPECT_TRUE(c.cycle.controller.fnn.learning);
  EXPECT_DOUBLE_EQ(c.cycle.controller.fnn.period_s, 0.008);
  EXPECT_DOUBLE_EQ(c.cycle.controller.reference_n, 750.0);
  EXPECT_DOUBLE_EQ(c.cycle.supervisor.override_min_pct, 40.0);
  EXPECT_EQ(c.cycle.supervisor.overload_reaction, core::OverloadReaction::kFeedHold);
  EXPECT_EQ(c.telemetry.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_TRUE(c.cycle.shutdown.feed_hold);
  EXPECT_EQ(c.simulation.scenario, "default");
  // Relative scenario paths are taken from the config file's folder.
  const DaemonConfig r =
      load_daemon_config_from_string("simulation:\n  scenario: ../scenarios/x.yaml\n", "/etc/cncfnn/cncfnnd.yaml");
  EXPECT_EQ(r.simulation.scenario, "/etc/scenarios/x.yaml");
}

// An empty file is the defaults: the member initialisers, nothing else.
TEST(DaemonConfig, EveryMissingKeyTakesTheStructDefault) {
  const DaemonConfig c = load_daemon_config_from_string("", "empty.yaml");
  EXPECT_EQ(daemon_config_to_yaml(c), daemon_config_to_yaml(DaemonConfig{}));
  // A section with one key keeps the defaults of its other keys.
  const DaemonConfig one = load_daemon_config_from_string("supervisor:\n  override_max_pct: 120\n", "one.yaml");
  EXPECT_DOUBLE_EQ(one.cycle.supervisor.override_max_pct, 120.0);
  EXPECT_DOUBLE_EQ(one.cycle.supervisor.override_min_pct, core::SafetySupervisorConfig{}.override_min_pct);
  EXPECT_EQ(one.rt.priority, RtSettings{}.priority);
}

// step_fraction has one source of truth, the controller's own default
// (docs/zhou-fnn.md: 1.0 settles 5-7 s after a depth step, 0.01 within 1 s).
TEST(DaemonConfig, StepFractionDefaultIsTheControllersAndTheShippedConfigKeepsIt) {
  const DaemonConfig c = load_daemon_config(std::string(CNCFNN_SOURCE_DIR) + "/config/cncfnnd.yaml");
  EXPECT_DOUBLE_EQ(c.cycle.controller.fnn.learning_config.step_fraction,
                   core::FnnFeedControllerConfig{}.learning_config.step_fraction);
  EXPECT_DOUBLE_EQ(c.cycle.controller.fnn.learning_config.step_fraction, 0.01);
}

TEST(DaemonConfig, UnknownKeyNamesFileLineTheKeyAndEveryAllowedKey) {
  const std::string text = "rt:\n  priority: 80\n  priorty: 80\n";
  const std::string e = load_error(text);
  EXPECT_NE(e.find("cncfnnd.yaml:3:3: rt.priorty: unknown key (known here: cpu, enabled, lock_memory, "
                   "prefault_stack_kib, priority, required)"),
            std::string::npos)
      << e;
  // An unknown section lists the top-level sections.
  const std::string top = load_error("shutdwn:\n  timeout_s: 5\n");
  EXPECT_NE(top.find("cncfnnd.yaml:1:1: shutdwn: unknown key (known here: conditioning, control_socket, controller, hal, logging, "
                     "loop, rt, shutdown, simulation, state, supervisor, teach_in, telemetry)"),
            std::string::npos)
      << top;
}

TEST(DaemonConfig, LinuxCncBackendAndItsKeys) {
  const DaemonConfig c = load_daemon_config_from_string(
      "hal:\n  cnc: linuxcnc\n  linuxcnc:\n    component: mill-1\n    linear_units: inch\n", "cncfnnd.yaml");
  EXPECT_EQ(c.hal.cnc, CncBackend::kLinuxCnc);
  EXPECT_EQ(c.hal.linuxcnc.component, "mill-1");
  EXPECT_EQ(c.hal.linuxcnc.linear_units, hal::linuxcnc::LinearUnits::kInch);
  const DaemonConfig d = load_daemon_config_from_string("", "empty.yaml");
  EXPECT_EQ(d.hal.linuxcnc.component, "cncfnn");
  EXPECT_EQ(d.hal.linuxcnc.linear_units, hal::linuxcnc::LinearUnits::kMm);
}

TEST(DaemonConfig, CanIdsMayBeWrittenInHexAndArePrintedInHex) {
  const DaemonConfig c = load_daemon_config_from_string(
      "hal:\n  can:\n    force_id: 0x111\n    override_id: 0X121\n    status_id: 306\n", "hex.yaml");
  EXPECT_EQ(c.hal.can.force_id, 0x111u);
  EXPECT_EQ(c.hal.can.override_id, 0x121u);
  EXPECT_EQ(c.hal.can.status_id, 306u);
  EXPECT_NE(daemon_config_to_yaml(c).find("force_id: 0x111 "), std::string::npos);
  // Range and form are checked as for decimal.
  EXPECT_NE(load_error("hal:\n  can:\n    force_id: 0x800\n").find("hal.can.force_id = 0x800: must be in [0, 2047]"),
            std::string::npos);
  EXPECT_NE(load_error("hal:\n  can:\n    force_id: 0x1g\n").find("hal.can.force_id = 0x1g: must be an integer"),
            std::string::npos);
}

// --print-config prints this text: it must load back to the same config.
TEST(DaemonConfig, PrintedEffectiveConfigLoadsBackEqual) {
  std::string text = "controller:\n  type: pi\n  pi:\n    tuning: margins\n    plant_gain_n_per_pct: 2.5\n"
                     "    plant_time_constant_s: 0.1\n    plant_dead_time_s: 0.03\nsimulation:\n"
                     "  faults:\n    - {kind: force_scale, start_s: 4, duration_s: 1, value: 3}\n"
                     "hal:\n  can:\n    force_id: 0x111\n";
  const DaemonConfig a = load_daemon_config_from_string(text, "/etc/cncfnn/a.yaml");
  const std::string printed = daemon_config_to_yaml(a);
  // tuning: margins prints the computed gains, which it accepts back (and only those).
  const std::string reload = printed;
  const DaemonConfig b = load_daemon_config_from_string(reload, "/elsewhere/b.yaml");
  EXPECT_EQ(daemon_config_to_yaml(b), printed);
  EXPECT_DOUBLE_EQ(b.cycle.controller.pi.kp_pct_per_n, a.cycle.controller.pi.kp_pct_per_n);
  EXPECT_EQ(b.simulation.injection.fault_count, 1u);
  // And the shipped file's effective text, which has no computed keys, loads back as is.
  const std::string shipped = test::effective_shipped_config();
  EXPECT_EQ(daemon_config_to_yaml(load_daemon_config_from_string(shipped, "x.yaml")), shipped);
}

TEST(DaemonConfig, PiGpmIsRejectedByTheDaemonWithTheWayToGetItsGains) {
  const std::string e = load_error("controller:\n  type: pi_gpm\n");
  EXPECT_NE(e.find("cncfnnd.yaml:2:9: controller.type = pi_gpm: pi_gpm is simulator only"), std::string::npos) << e;
  EXPECT_NE(e.find("use type: pi with pi.tuning: margins"), std::string::npos) << e;
}

// A stop ramp that cannot end within the stop bound would be cut short by the
// hard stop on every stop: rejected at load, naming the keys, values and limit.
TEST(DaemonConfig, StopRampThatCannotFinishWithinTheStopBoundIsRejected) {
  const std::string slow = "shutdown:\n  ramp_pct_per_s: 1\n";
  const std::string e = load_error(slow);
  EXPECT_NE(e.find("cncfnnd.yaml:2:19: shutdown.ramp_pct_per_s = 1: the stop ramp from supervisor.override_max_pct = "
                   "150 to shutdown.target_pct = 0 takes 150 s + 0.5 s feed-hold confirmation, more than "
                   "shutdown.timeout_s = 5 s; needs ramp_pct_per_s >= 33.4 or a longer timeout_s"),
            std::string::npos)
      << e;
  // The same ramp with a bound that holds it loads.
  EXPECT_EQ(load_error(slow + "  timeout_s: 151\n"), "");
  // Without feed hold only the ramp counts: 150 % at 30 %/s = 5 s fits 5 s.
  EXPECT_NE(load_error("shutdown:\n  ramp_pct_per_s: 30\n").find("takes 5 s + 0.5 s"), std::string::npos);
  EXPECT_EQ(load_error("shutdown:\n  ramp_pct_per_s: 30\n  feed_hold: false\n"), "");
  // The bound itself is range-checked.
  EXPECT_NE(load_error("shutdown:\n  timeout_s: 0\n").find("shutdown.timeout_s = 0: must be in (0, 3600]"),
            std::string::npos);
}

TEST(DaemonConfig, FuzzyIsTheFnnWithoutLearning) {
  const DaemonConfig c = load_daemon_config_from_string("controller:\n  type: fuzzy\n", "cncfnnd.yaml");
  EXPECT_EQ(c.cycle.controller.kind, control::ControllerKind::kFuzzy);
  EXPECT_FALSE(c.cycle.controller.fnn.learning);
}

TEST(DaemonConfig, MpcRunsInTheDaemonWithTheSupervisorsBox) {
  const DaemonConfig c = load_daemon_config_from_string(
      "controller:\n  type: mpc\n  mpc:\n    horizon_steps: 25\n    prior_gain_n_per_pct: 4\n", "cncfnnd.yaml");
  EXPECT_EQ(c.cycle.controller.kind, control::ControllerKind::kMpc);
  EXPECT_EQ(c.cycle.controller.mpc.horizon_steps, 25);
  EXPECT_DOUBLE_EQ(c.cycle.controller.mpc.prior_gain_n_per_pct, 4.0);
  EXPECT_DOUBLE_EQ(c.cycle.controller.mpc.max_override_pct, c.cycle.supervisor.override_max_pct);
  EXPECT_DOUBLE_EQ(c.cycle.controller.mpc.slew_up_pct_per_s, c.cycle.supervisor.slew_up_pct_per_s);
  EXPECT_DOUBLE_EQ(c.cycle.controller.mpc.period_s, 0.008);
}

struct BadCase {
  const char* name;
  const char* text;      // a whole config file: every key it does not name is at its default
  const char* expected;  // substring of the error, with line and column where the value has one
};

class BadDaemonConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadDaemonConfig, IsRejectedNamingFileLineKeyValueAndRange) {
  const BadCase& c = GetParam();
  const std::string e = load_error(c.text);
  EXPECT_NE(e.find(c.expected), std::string::npos) << "error was:\n" << e;
}

INSTANTIATE_TEST_SUITE_P(
    AllKinds, BadDaemonConfig,
    ::testing::Values(
        BadCase{"out_of_range", "loop:\n  period_us: 50\n",
                "cncfnnd.yaml:2:14: loop.period_us = 50: must be in [100, 1e+05]"},
        BadCase{"unknown_key", "rt:\n  priorty: 80\n", "cncfnnd.yaml:2:3: rt.priorty: unknown key"},
        BadCase{"wrong_type_number", "rt:\n  priority: high\n",
                "cncfnnd.yaml:2:13: rt.priority = high: must be an integer in [1, 99]"},
        BadCase{"wrong_type_bool", "rt:\n  required: 0\n", "cncfnnd.yaml:2:13: rt.required = 0: must be true or false"},
        BadCase{"bad_enum", "controller:\n  type: fzzy\n",
                "controller.type = fzzy: must be one of {fnn, fuzzy, pi, constant, pi_gpm, mpc}"},
        BadCase{"bad_backend", "hal:\n  force_source: kistler\n",
                "hal.force_source = kistler: must be one of {emulated, socketcan, comedi}"},
        BadCase{"section_not_a_mapping", "shutdown: 5\n", "cncfnnd.yaml:1:11: shutdown = 5: must be a mapping"},
        BadCase{"fmin_above_fmax", "supervisor:\n  override_min_pct: 160\n",
                "cncfnnd.yaml:2:21: supervisor.override_min_pct = 160: must not exceed override_max_pct (150)"},
        BadCase{"hysteresis_inverted", "supervisor:\n  cut_off_force_n: 300\n",
                "supervisor.cut_off_force_n = 300: must be below cut_on_force_n (150)"},
        BadCase{"controller_period_not_multiple", "controller:\n  period_us: 8500\n",
                "controller.period_us = 8500: must be a multiple of loop.period_us (1000)"},
        BadCase{"open_interval", "controller:\n  fnn:\n    learning:\n      cost_filter: 0\n",
                "controller.fnn.learning.cost_filter = 0: must be in (0, 1]"},
        BadCase{"learner_rule", "controller:\n  fnn:\n    learning:\n      step_fraction: 1.8\n",
                "controller.fnn.learning.step_fraction = 1.8: rejected by the controller: learning.step_fraction"},
        BadCase{"mpc_moves_above_horizon", "controller:\n  mpc:\n    horizon_steps: 5\n    control_moves: 6\n",
                "controller.mpc.control_moves = 6: must not exceed horizon_steps (5)"},
        BadCase{"mpc_horizon_range", "controller:\n  mpc:\n    horizon_steps: 61\n",
                "cncfnnd.yaml:3:20: controller.mpc.horizon_steps = 61: must be in [1, 60]"},
        BadCase{"model_file_path", "state:\n  model_file: ../x.txt\n",
                "state.model_file = ../x.txt: must be a file name, not a path"},
        BadCase{"required_rt_without_rt", "rt:\n  enabled: false\n  required: true\n",
                "rt.required = true: cannot be true while rt.enabled is false"},
        BadCase{"can_id_twice", "hal:\n  can:\n    override_id: 0x110\n",
                "hal.can.override_id = 0x110: CAN ID used twice"},
        BadCase{"bad_cnc_backend", "hal:\n  cnc: mach3\n",
                "hal.cnc = mach3: must be one of {sim_fanuc, socketcan, linuxcnc}"},
        BadCase{"linuxcnc_component_name", "hal:\n  cnc: linuxcnc\n  linuxcnc:\n    component: cnc fnn\n",
                "cncfnnd.yaml:4:16: hal.linuxcnc.component = cnc fnn: must contain only letters, digits, '_' and '-'"},
        BadCase{"linuxcnc_units", "hal:\n  linuxcnc:\n    linear_units: cm\n",
                "hal.linuxcnc.linear_units = cm: must be one of {mm, inch}"},
        BadCase{"duplicate_key", "rt:\n  priority: 80\n  priority: 81\n", "duplicate key"},
        BadCase{"bad_membership", "controller:\n  fnn:\n    membership: triangle\n",
                "controller.fnn.membership = triangle: must be one of {gaussian, fnn5}"},
        BadCase{"membership_list_too_long", "controller:\n  fnn:\n    membership: [gaussian, fnn5, fnn5]\n",
                "controller.fnn.membership = [gaussian, fnn5, fnn5]: must be one of {gaussian, fnn5} or a list of 2 "
                "of them (one per input: e, ec)"},
        BadCase{"membership_list_bad_word", "controller:\n  fnn:\n    membership: [gaussian, triangle]\n",
                "controller.fnn.membership[1] = triangle: must be one of {gaussian, fnn5}"},
        BadCase{"bad_pi_tuning", "controller:\n  pi:\n    tuning: auto\n",
                "controller.pi.tuning = auto: must be one of {fixed, margins}"},
        BadCase{"margins_without_model", "controller:\n  pi:\n    tuning: margins\n",
                "controller.pi.tuning = margins: margins needs plant_gain_n_per_pct > 0 and plant_time_constant_s > 0"},
        BadCase{"fixed_gains_with_margins",
                "controller:\n  pi:\n    tuning: margins\n    plant_gain_n_per_pct: 2.5\n"
                "    plant_time_constant_s: 0.1\n    kp_pct_per_n: 0.2\n",
                "cncfnnd.yaml:6:19: controller.pi.kp_pct_per_n = 0.2: is computed with tuning: margins"},
        BadCase{"unreachable_margins",
                "controller:\n  pi:\n    tuning: margins\n    plant_gain_n_per_pct: 2.5\n    plant_time_constant_s: 0.1\n"
                "    plant_dead_time_s: 0.03\n    gain_margin: 20\n    phase_margin_deg: 10\n",
                "no stable PI controller gives Am = 20, phi_m = 10 deg"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(DaemonConfig, Fnn5MembershipIsPassedToTheController) {
  const DaemonConfig c = load_daemon_config_from_string(
      replace_once(shipped_config(), "membership: gaussian", "membership: fnn5"), "cncfnnd.yaml");
  EXPECT_EQ(c.cycle.controller.fnn.membership[0], core::MembershipKind::kFnn5);
  EXPECT_EQ(c.cycle.controller.fnn.membership[1], core::MembershipKind::kFnn5);
  EXPECT_DOUBLE_EQ(c.cycle.controller.fnn.learning_config.eta_w23, 0.01);
  const core::FnnFeedController ctl(c.cycle.controller.fnn);
  EXPECT_EQ(core::membership_list(ctl.model().shape), "fnn5,fnn5");
  EXPECT_EQ(ctl.model().params.w23.rows(), 14);
}

TEST(DaemonConfig, MembershipListGivesEachInputItsOwnKind) {
  const DaemonConfig c = load_daemon_config_from_string(
      replace_once(shipped_config(), "membership: gaussian", "membership: [gaussian, fnn5]"), "cncfnnd.yaml");
  EXPECT_EQ(c.cycle.controller.fnn.membership[0], core::MembershipKind::kGaussian);
  EXPECT_EQ(c.cycle.controller.fnn.membership[1], core::MembershipKind::kFnn5);
  const core::FnnFeedController ctl(c.cycle.controller.fnn);
  EXPECT_EQ(core::membership_list(ctl.model().shape), "gaussian,fnn5");
  EXPECT_EQ(ctl.model().params.w23.rows(), 7);  // ec's terms only
}

TEST(DaemonConfig, BadMembershipListNamesFileLineKeyValueAndTheAllowedSet) {
  const std::string yaml = replace_once(shipped_config(), "membership: gaussian", "membership: [fnn5]");
  const std::size_t pos = yaml.find("membership: [fnn5]");
  const int line = 1 + static_cast<int>(std::count(yaml.begin(), yaml.begin() + static_cast<long>(pos), '\n'));
  const std::string e = load_error(yaml);
  EXPECT_NE(e.find("cncfnnd.yaml:" + std::to_string(line) + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("controller.fnn.membership = [fnn5]: must be one of {gaussian, fnn5} or a list of 2 of them"),
            std::string::npos)
      << e;
}

// The daemon's persistence path for an FNN5 model: learn (w23 moves), save as
// model text, warm-start a controller built from the same config. The file
// carries the eq. (22) anchors (fnn5_anchor lines), so the warm network is the
// running one bit for bit. Without those lines (a file of the older writer)
// the loaded network locates every anchor afresh and differs from the running
// one where a refresh moves a term to another extremum (docs/lee-teng.md).
TEST(DaemonConfig, Fnn5ModelSavedAndWarmStartedIsTheRunningNetworkBitForBit) {
  const DaemonConfig c = load_daemon_config_from_string(
      replace_once(shipped_config(), "membership: gaussian", "membership: fnn5"), "cncfnnd.yaml");
  core::FnnFeedController a(c.cycle.controller.fnn);
  const Eigen::MatrixXd start = a.model().params.w23;
  double force = 0.0, ov = 100.0;
  for (int k = 0; k < 3000; ++k) {
    force += 0.3 * (7.5 * ov * (k % 1000 < 500 ? 1.0 : 1.3) - force);
    ov = a.step({force, 750.0, ov, 0.008, true}).override_pct;
  }
  const core::FnnModel saved = a.model();
  ASSERT_GT((saved.params.w23 - start).cwiseAbs().maxCoeff(), 0.0) << "w23 did not learn";
  const std::string text = core::model_to_text(saved);
  const core::FnnModel loaded = core::model_from_text(text, "model.txt");
  EXPECT_EQ(loaded.params.w23, saved.params.w23);
  EXPECT_EQ(loaded.params.fnn5_anchor, saved.params.fnn5_anchor);
  core::FnnFeedController b(c.cycle.controller.fnn);
  b.load_model(loaded);
  // The same text without its anchor lines (and its checksum recomputed).
  std::string old_text;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = text.find('\n', pos) + 1;
    const std::string line = text.substr(pos, end - pos);
    if (line.rfind("fnn5_anchor ", 0) != 0 && line.rfind("crc32 ", 0) != 0) old_text += line;
    pos = end;
  }
  char crc[32];
  std::snprintf(crc, sizeof crc, "crc32 %08x\n", core::crc32(old_text));
  old_text += crc;
  core::FnnFeedController relocated(c.cycle.controller.fnn);
  relocated.load_model(core::model_from_text(old_text, "old-model.txt"));
  core::FnnNetwork running = a.network();
  core::FnnNetwork warm = b.network();
  core::FnnNetwork fresh = relocated.network();
  double worst = 0.0, moved = 0.0;
  for (double e = -6.0; e <= 6.0; e += 0.25) {
    for (double ec = -6.0; ec <= 6.0; ec += 0.25) {
      const Eigen::Vector2d x(e, ec);
      const double r = running.forward(x)(0);
      worst = std::max(worst, std::abs(r - warm.forward(x)(0)));
      moved = std::max(moved, std::abs(r - fresh.forward(x)(0)));
    }
  }
  std::printf("FNN5 warm start after 3000 steps: largest output difference %.3g (universe units); "
              "loaded without the anchors (anchors re-located): %.3g\n", worst, moved);
  EXPECT_EQ(worst, 0.0) << "the warm network is not the running one";
  EXPECT_GT(moved, 0.0) << "test no longer shows what the anchors are for";
}

TEST(DaemonConfig, PiGainsFromAPlantModelAndMarginsInsteadOfFixedGains) {
  const std::string text = "controller:\n  type: pi\n  pi:\n    tuning: margins\n    plant_gain_n_per_pct: 2.5\n"
                           "    plant_time_constant_s: 0.1\n    plant_dead_time_s: 0.03\n    gain_margin: 3\n"
                           "    phase_margin_deg: 60\n";
  const DaemonConfig c = load_daemon_config_from_string(text, "cncfnnd.yaml");
  const core::PiFeedControllerConfig& pi = c.cycle.controller.pi;
  const control::PiMarginSettings& margins = c.cycle.controller.pi_margins;
  ASSERT_TRUE(margins.enabled);
  ASSERT_TRUE(pi.tuned_from_margins);
  const core::PiMarginTuning t =
      core::tune_pi_from_margins({2.5, 0.1, 0.03}, {3.0, 60.0}, 1e-6 * static_cast<double>(c.cycle.controller.period_us), {});
  EXPECT_DOUBLE_EQ(pi.kp_pct_per_n, t.config.kp_pct_per_n);
  EXPECT_DOUBLE_EQ(pi.ki_pct_per_n_s, t.config.ki_pct_per_n_s);
  EXPECT_NEAR(margins.achieved.gain_margin, 3.0, 0.03);
  EXPECT_NEAR(margins.achieved.phase_margin_rad * 180.0 / 3.141592653589793, 60.0, 0.6);
}

TEST(DaemonConfig, EveryProblemIsReportedAtOnce) {
  std::string text = shipped_config();
  text = replace_once(text, "period_us: 1000 ", "period_us: 50 ");
  text = replace_once(text, "priority: 80 ", "priority: 0 ");
  text = replace_once(text, "override_max_pct: 150 ", "override_max_pct: 999 ");
  const std::string e = load_error(text);
  EXPECT_NE(e.find("3 problems"), std::string::npos) << e;
}

// The sections a scenario shares with the daemon (loop, conditioning,
// controller, supervisor): every key of one is a key of the other, with the
// same unit, range and default. Shown on the public key tables, so a second
// schema for either would show here.
TEST(SharedSchema, EveryControlCycleKeyHasTheSameUnitRangeAndDefaultInDaemonAndScenario) {
  const std::vector<config::SchemaRow> daemon = daemon_config_rows();
  const std::vector<config::SchemaRow> scenario = sim::scenario_rows();
  auto shared_section = [](const std::string& key) {
    for (const char* s : {"loop.", "conditioning.", "controller.", "supervisor."}) {
      if (key.rfind(s, 0) == 0) return true;
    }
    return false;
  };
  int shared = 0;
  for (const config::SchemaRow& d : daemon) {
    if (!shared_section(d.key)) continue;
    const auto s = std::find_if(scenario.begin(), scenario.end(), [&](const auto& r) { return r.key == d.key; });
    ASSERT_NE(s, scenario.end()) << d.key << " is a daemon key but not a scenario key";
    EXPECT_EQ(s->allowed, d.allowed) << d.key;
    EXPECT_EQ(s->unit, d.unit) << d.key;
    EXPECT_EQ(s->default_value, d.default_value) << d.key;
    ++shared;
  }
  for (const config::SchemaRow& s : scenario) {
    if (!shared_section(s.key)) continue;
    EXPECT_TRUE(std::any_of(daemon.begin(), daemon.end(), [&](const auto& r) { return r.key == s.key; }))
        << s.key << " is a scenario key but not a daemon key";
  }
  // Every FNN learning key (36 before: 21 in the daemon) is in both.
  EXPECT_GE(shared, 90);
  EXPECT_TRUE(std::any_of(daemon.begin(), daemon.end(),
                          [](const auto& r) { return r.key == "controller.fnn.learning.weight_wa"; }));
}

// The controller section of the full effective text of a scenario: the lines
// from "controller:" to the next top-level key.
std::string section_of(const std::string& yaml, const std::string& name) {
  const std::size_t from = yaml.find("\n" + name + ":") + 1;
  std::size_t to = from;
  do {
    to = yaml.find('\n', to) + 1;
  } while (to < yaml.size() && (yaml[to] == ' ' || yaml[to] == '#'));
  return yaml.substr(from, to - from);
}

// A controller tuned in the simulator goes to the machine by pasting the
// scenario's `controller:` section into cncfnnd.yaml, unchanged.
TEST(SharedSchema, AScenariosControllerSectionPastesIntoTheDaemonConfigUnchanged) {
  const std::string file = std::string(CNCFNN_SOURCE_DIR) + "/scenarios/fig05_depth_steps_up.yaml";
  std::string tuned = test::read_text(file);
  // Tuned away from every default, as a tuning session would leave it.
  tuned += "controller:\n  type: pi\n  reference_n: 700\n  period_us: 4000\n  fnn:\n    membership: [gaussian, fnn5]\n"
           "    learning:\n      step_fraction: 0.05\n      weight_wa: 0.5\n  pi:\n    kp_pct_per_n: 0.2\n"
           "    windup_tolerance_pct: 2\n  constant:\n    override_pct: 90\n";
  const sim::Scenario scenario = sim::parse_scenario(tuned, file);
  const std::string section = section_of(tuned, "controller");
  ASSERT_EQ(section.rfind("controller:\n", 0), 0u) << section;
  const DaemonConfig daemon = load_daemon_config_from_string(test::read_text(std::string(CNCFNN_SOURCE_DIR) +
                                                                             "/config/cncfnnd.yaml") + section,
                                                             "cncfnnd.yaml");
  const control::ControllerSettings& a = scenario.cycle.controller;
  const control::ControllerSettings& b = daemon.cycle.controller;
  EXPECT_EQ(a.kind, control::ControllerKind::kPi);
  EXPECT_EQ(b.kind, a.kind);
  EXPECT_EQ(b.reference_n, a.reference_n);
  EXPECT_EQ(b.period_us, a.period_us);
  EXPECT_EQ(b.fnn.membership[1], a.fnn.membership[1]);
  EXPECT_EQ(b.fnn.period_s, a.fnn.period_s);
  EXPECT_EQ(b.fnn.learning_config.step_fraction, 0.05);
  EXPECT_EQ(b.fnn.learning_config.weight_wa, a.fnn.learning_config.weight_wa);
  EXPECT_EQ(b.pi.kp_pct_per_n, a.pi.kp_pct_per_n);
  EXPECT_EQ(b.pi.windup_tolerance_pct, 2.0);
  EXPECT_EQ(b.constant.override_pct, a.constant.override_pct);
  // Every key of the section, printed through the one schema, is equal.
  auto printed = [](control::ControllerSettings c) {
    return config::schema_to_yaml([&](config::SchemaVisitor& v) { control::controller_schema(v, c); });
  };
  EXPECT_EQ(printed(b), printed(a));
  // And the full effective scenario's controller section (every key) pastes just as well.
  const std::string full = section_of(sim::scenario_to_yaml(scenario), "controller");
  const DaemonConfig d2 = load_daemon_config_from_string(full, "cncfnnd.yaml");
  EXPECT_EQ(printed(d2.cycle.controller), printed(a));
}

}  // namespace
}  // namespace cncfnn::daemon

namespace cncfnn::daemon {
namespace {

TEST(DaemonConfig, FaultInjectionWindowsAreRead) {
  std::string text = shipped_config();
  text = replace_once(text, "  faults: []",
                      "  faults:\n    - {kind: stale, start_s: 2, duration_s: 0.5, value: 0}\n"
                      "    - {kind: force_scale, start_s: 4, duration_s: 1, value: 3}");
  const DaemonConfig c = load_daemon_config_from_string(text, "cncfnnd.yaml");
  ASSERT_EQ(c.simulation.injection.fault_count, 2u);
  EXPECT_EQ(c.simulation.injection.faults[0].kind, sim::InjectedFault::kStale);
  EXPECT_DOUBLE_EQ(c.simulation.injection.faults[1].value, 3.0);
  const std::string bad = load_error(replace_once(shipped_config(), "  faults: []",
                                                  "  faults:\n    - {kind: smoke, start_s: 2, duration_s: 0.5, value: 0}"));
  EXPECT_NE(bad.find("simulation.faults[0].kind = smoke: must be one of"), std::string::npos) << bad;
}

}  // namespace
}  // namespace cncfnn::daemon
