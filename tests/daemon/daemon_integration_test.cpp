// cncfnnd end to end: the real executable on the embedded simulation,
// observed over LCM from this process.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "config/model_store.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/fnn_model.hpp"
#include "daemon/daemon_config.hpp"
#include "core/safety_supervisor.hpp"
#include "sim/scenario.hpp"
#include "tests/daemon/daemon_process.hpp"
#include "tests/daemon/lcm_capture.hpp"
#include "tests/daemon/effective_config.hpp"
#include "tests/support/config_text.hpp"

namespace cncfnn::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string shipped_config() { return effective_shipped_config(); }

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

class DaemonIntegration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // udpm needs a multicast route even on loopback (the daemon's error names this fix).
    if (geteuid() == 0) (void)std::system("ip route replace 239.255.0.0/16 dev lo 2>/dev/null");
  }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("cncfnnd-it-" + std::to_string(getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "state");
    // A port of our own, so parallel tests (also those of other build trees
    // on this host, hence the pid) do not hear each other.
    port_ = 20000 + static_cast<int>(std::hash<std::string>{}(info->name() + std::to_string(::getpid())) % 20000);
    url_ = "udpm://239.255.76.67:" + std::to_string(port_) + "?ttl=0";
    // The listener gets a big socket buffer: on a loaded host a starved test
    // thread must not lose datagrams (LCM over UDP does not retransmit).
    capture_url_ = url_ + "&recv_buf_size=4194304";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  /// The shipped config with this test's LCM URL and a less demanding RT setting.
  std::string base_config() const {
    std::string c = shipped_config();
    c = replace_once(c, "\"udpm://239.255.76.67:7667?ttl=0\"", "\"" + url_ + "\"");
    c = replace_once(c, "  cpu: 1", "  cpu: -1");
    return c;
  }
  fs::path write_config(const std::string& text, const std::string& name = "cncfnnd.yaml") const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  std::vector<std::string> args(const fs::path& config, double run_for_s = 0.0) const {
    std::vector<std::string> a = {"--config", config.string(), "--state-dir", (dir_ / "state").string()};
    if (run_for_s > 0.0) {
      a.push_back("--run-for-s");
      a.push_back(std::to_string(run_for_s));
    }
    return a;
  }
  fs::path dir_;
  int port_ = 0;
  std::string url_;
  std::string capture_url_;
};

// Mean conditioned force in control mode over records with t in [t0, t1).
[[maybe_unused]] double mean_force_in_control(const std::vector<TimedStatus>& st, std::int64_t t0, std::int64_t t1) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : st) {
    if (s.msg.t_ns >= t0 && s.msg.t_ns < t1 && s.msg.mode == static_cast<int8_t>(core::SupervisorMode::kControl)) {
      sum += s.msg.force_n;
      ++n;
    }
  }
  return n > 0 ? sum / n : -1.0;
}

TEST_F(DaemonIntegration, RegulatesPublishesAtTheLoopRateAndStopsSafelyOnSigterm) {
  LcmCapture cap(capture_url_);
  ASSERT_TRUE(cap.good());
  DaemonProcess d(args(write_config(base_config())), dir_ / "out.log");
  ASSERT_TRUE(d.wait_for_output("backends active", 10.0)) << d.output();
  sleep_s(18.0);  // air, then the shallow section (feed may pin at FMAX), then the deep one
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait_exit(10.0), 0) << d.output();
  sleep_s(0.2);
  const auto st = cap.status_in_cycle_order();
  ASSERT_GT(st.size(), 5000u) << d.output();
  std::size_t swapped = 0;  // arrived out of cycle order (UDP on a loaded host): reported, not a failure
  {
    const auto arrived = cap.status();
    for (std::size_t i = 1; i < arrived.size(); ++i) swapped += arrived[i].msg.cycle < arrived[i - 1].msg.cycle;
  }
  RecordProperty("status_arrived_out_of_order", static_cast<int>(swapped));

  // Rate: one status per 1 ms cycle, nothing lost between processes.
  const auto& first = st.front().msg;
  const auto& last = st.back().msg;
  const double span_s = static_cast<double>(last.t_ns - first.t_ns) * 1e-9;
  // (a deadline missed under host load is skipped, not made up: a few % at most)
  EXPECT_NEAR(static_cast<double>(last.cycle - first.cycle) / span_s, 1000.0, 50.0);
  EXPECT_GE(static_cast<double>(st.size()), 0.99 * static_cast<double>(last.cycle - first.cycle + 1));
  // The live view: every 20th cycle (the shipped status_decimation), alone.
  const auto live = cap.live_status();
  EXPECT_GE(static_cast<double>(live.size()), 0.99 * static_cast<double>(last.cycle - first.cycle + 1) / 20.0);
  for (const auto& s : live) EXPECT_EQ(s.msg.cycle % 20, 0) << s.msg.cycle;
  // Fields.
  bool saw_learning = false;
  bool saw_ebp_or_sn = false;
  std::int64_t prev_t = 0;
  std::int64_t prev_cycle = -1;
  for (const auto& s : st) {
    ASSERT_LT(s.size_bytes, 1400);
    // One daemon, each cycle once, stamped in time order (a second daemon
    // on this port would repeat cycle numbers).
    ASSERT_GT(s.msg.cycle, prev_cycle) << swapped << " status messages arrived out of order";
    ASSERT_GT(s.msg.t_ns, prev_t) << "cycle " << s.msg.cycle;
    prev_cycle = s.msg.cycle;
    prev_t = s.msg.t_ns;
    EXPECT_DOUBLE_EQ(s.msg.reference_n, 750.0);
    saw_learning |= s.msg.learning;
    saw_ebp_or_sn |= s.msg.phase == 1 || s.msg.phase == 2;
  }
  EXPECT_TRUE(saw_learning);
  EXPECT_TRUE(saw_ebp_or_sn);
  std::vector<int> samples;
  for (const auto& x : st) samples.push_back(x.msg.samples);
  std::nth_element(samples.begin(), samples.begin() + static_cast<long>(samples.size() / 2), samples.end());
  const int scans_per_ms = static_cast<int>(sim::default_scenario().machine.adc.scan_rate_hz / 1000.0);
  EXPECT_EQ(samples[samples.size() / 2], scans_per_ms);  // one block per 1 ms (more after a late wake-up)

  // Regulated towards 750 N: wherever the override is not pinned at FMIN/FMAX,
  // the force stays near the reference; pinned at FMAX, it is below it (the
  // programmed feed cannot reach 750 N there) and the controller asks for more.
  constexpr std::int32_t kClamped = core::kSupFlagClampedMin | core::kSupFlagClampedMax;
  double sum_free = 0.0;
  int n_free = 0;
  int n_max_above = 0;
  for (const auto& s : st) {
    if (s.msg.mode != static_cast<int8_t>(core::SupervisorMode::kControl)) continue;
    if ((s.msg.supervisor_flags & kClamped) == 0) {
      sum_free += s.msg.force_n;
      ++n_free;
    } else if ((s.msg.supervisor_flags & core::kSupFlagClampedMax) != 0 && s.msg.force_n > 750.0 * 1.05) {
      ++n_max_above;
    }
  }
  ASSERT_GT(n_free, 1000) << d.output();
  EXPECT_NEAR(sum_free / n_free, 750.0, 0.15 * 750.0) << d.output();
  EXPECT_EQ(n_max_above, 0);

  // Safe state: the last records show the ramp to 0 % and the feed hold.
  EXPECT_TRUE(last.feed_hold);
  EXPECT_EQ(last.override_cmd_pct, 0);

  // Model snapshots at about 1 Hz, with the network's sizes.
  const auto models = cap.models();
  EXPECT_GE(models.size(), 10u);
  ASSERT_FALSE(models.empty());
  EXPECT_EQ(models.back().controller, "fnn");
  EXPECT_EQ(models.back().n_rules, 49);
  EXPECT_EQ(models.back().consequents.at(0).size(), 49u);

  // Every counter once a second on CNCFNN_HEALTH: totals that only grow, the
  // emulated chain's scans, nothing lost on the way out.
  const auto health = cap.health();
  EXPECT_GE(health.size(), 15u);
  ASSERT_FALSE(health.empty());
  for (std::size_t i = 1; i < health.size(); ++i) {
    EXPECT_GT(health[i].cycles, health[i - 1].cycles);
    EXPECT_GE(health[i].force.frames_ok, health[i - 1].force.frames_ok);
  }
  const auto& h = health.back();
  EXPECT_GT(h.force.frames_ok, 10 * h.cycles / 2);  // 10 scans per 1 ms cycle
  EXPECT_EQ(h.force.frames_rejected, 0);
  EXPECT_GT(h.controller_steps, 1000);
  EXPECT_EQ(h.lcm_send_failures, 0);
  EXPECT_EQ(h.model_save_failures, 0);

  // The persisted model loads.
  const core::FnnModel m = config::load_model(dir_ / "state" / "model.txt");
  EXPECT_GT(m.learner.updates, 100u);

  // Warm restart: the first snapshot (before any cutting) is the saved model.
  LcmCapture cap2(capture_url_);
  DaemonProcess d2(args(dir_ / "cncfnnd.yaml", 2.0), dir_ / "out2.log");
  EXPECT_EQ(d2.wait_exit(15.0), 0) << d2.output();
  EXPECT_NE(d2.output().find("warm start from"), std::string::npos) << d2.output();
  sleep_s(0.2);
  const auto models2 = cap2.models();
  ASSERT_FALSE(models2.empty());
  for (int r = 0; r < 49; ++r) {
    EXPECT_DOUBLE_EQ(models2.front().consequents.at(0).at(static_cast<std::size_t>(r)), m.params.we(0, r));
  }
  EXPECT_EQ(models2.front().learning_steps, static_cast<std::int64_t>(m.learner.updates));
}

// The trace is the recording channel: a receiver that keeps up gets every
// cycle the daemon ran, from cycle 0 to the last one of the safe stop (the
// partial batch is flushed), each once, in whole batches of trace_batch.
TEST_F(DaemonIntegration, TheTraceCarriesEveryCycleOfARunToTheReceiverWithoutAGap) {
  LcmCapture cap(capture_url_);
  ASSERT_TRUE(cap.good());
  DaemonProcess d(args(write_config(base_config()), 3.0), dir_ / "out.log");
  ASSERT_EQ(d.wait_exit(20.0), 0) << d.output();
  sleep_s(0.3);
  const std::string out = d.output();
  const std::string stopped = "stopped in the safe state: ";  // N cycles, ...
  const std::size_t at = out.find(stopped);
  ASSERT_NE(at, std::string::npos) << out;
  const std::int64_t ran = std::stoll(out.substr(at + stopped.size()));
  ASSERT_GT(ran, 2000) << out;

  const auto st = cap.status_in_cycle_order();
  std::int64_t missing = 0, repeated = 0;
  std::int64_t expected = 0;
  for (const auto& s : st) {
    if (s.msg.cycle < expected) {
      ++repeated;
      continue;
    }
    missing += s.msg.cycle - expected;
    expected = s.msg.cycle + 1;
  }
  missing += ran - expected;  // cycles after the last one received
  const std::int64_t daemon_drops = st.empty() ? -1 : st.back().msg.telemetry_drops;
  EXPECT_EQ(missing, 0) << "received " << st.size() << " of " << ran << " cycles; the daemon's own queue dropped "
                        << daemon_drops;
  EXPECT_EQ(repeated, 0);
  EXPECT_EQ(static_cast<std::int64_t>(st.size()), ran);
  EXPECT_EQ(daemon_drops, 0);
  // Whole batches of 10 (the shipped trace_batch), except the stop's last one.
  cncfnn_lcm::trace_t batch{};
  batch.records.resize(10);
  batch.n = 10;
  const auto full = static_cast<std::size_t>(batch.getEncodedSize());
  std::size_t partial = 0;
  for (const auto& s : st) partial += static_cast<std::size_t>(s.size_bytes) != full;
  EXPECT_LT(partial, 10u) << "records that came in a batch smaller than 10";
}

TEST_F(DaemonIntegration, CorruptPersistedModelIsKeptAsideAndTheDefaultModelIsUsed) {
  std::ofstream(dir_ / "state" / "model.txt") << "cncfnn-model 1\nshape 2 7 1 min gaussian\nwa 0.02\n";
  DaemonProcess d(args(write_config(base_config()), 1.5), dir_ / "out.log");
  EXPECT_EQ(d.wait_exit(15.0), 0) << d.output();
  EXPECT_NE(d.output().find("persisted model rejected"), std::string::npos) << d.output();
  bool aside = false;
  for (const auto& e : fs::directory_iterator(dir_ / "state")) {
    aside |= e.path().filename().string().rfind("model.txt.bad-", 0) == 0;
  }
  EXPECT_TRUE(aside);
  EXPECT_NO_THROW((void)config::load_model(dir_ / "state" / "model.txt"));  // a fresh, valid one was saved
}

// A valid model of another shape (5 terms) used to be refused ("does not fit
// this controller") and then overwritten by the shutdown save.
TEST_F(DaemonIntegration, PersistedModelOfAnotherShapeIsKeptAsideUnchangedThroughTheSave) {
  core::FnnShape five;  // 2 inputs, 1 output, min, Gaussian: the controller's but for the terms
  five.terms = 5;
  const fs::path model = dir_ / "state" / "model.txt";
  config::save_model_atomic(model, core::make_default_model(five, {0.02, 0.0003}, {0.5}));
  const std::string original = read_text(model.string());
  DaemonProcess d(args(write_config(base_config()), 1.5), dir_ / "out.log");
  EXPECT_EQ(d.wait_exit(15.0), 0) << d.output();
  EXPECT_NE(d.output().find("does not fit this controller"), std::string::npos) << d.output();
  EXPECT_NE(d.output().find("model saved"), std::string::npos) << d.output();
  std::vector<fs::path> aside;
  for (const auto& e : fs::directory_iterator(dir_ / "state")) {
    if (e.path().filename().string().rfind("model.txt.bad-", 0) == 0) aside.push_back(e.path());
  }
  ASSERT_EQ(aside.size(), 1u) << d.output();
  EXPECT_NE(d.output().find("kept aside as " + aside[0].string()), std::string::npos) << d.output();
  EXPECT_EQ(read_text(aside[0].string()), original);
  EXPECT_EQ(config::load_model(model).shape.terms, 7);  // the default model, saved beside it
}

// The scaling factors are learned: a persisted model keeps its own, and the
// start says so when the config would give others (docs/daemon.md).
TEST_F(DaemonIntegration, PersistedScalingOtherThanTheConfigsIsKeptAndSaidAtStart) {
  const daemon::DaemonConfig cfg = daemon::load_daemon_config_from_string(base_config(), "cncfnnd.yaml");
  core::FnnFeedControllerConfig other = cfg.cycle.controller.fnn;
  other.output_gain_pct = 2.0 * cfg.cycle.controller.fnn.output_gain_pct;
  const fs::path model = dir_ / "state" / "model.txt";
  config::save_model_atomic(model, other.default_model());
  DaemonProcess d(args(write_config(base_config()), 1.0), dir_ / "out.log");
  EXPECT_EQ(d.wait_exit(15.0), 0) << d.output();
  EXPECT_NE(d.output().find("keeps its learned scaling"), std::string::npos) << d.output();
  EXPECT_NE(d.output().find("move the model file away"), std::string::npos) << d.output();
  // Kept through the save (in the air nothing learns: the gain is the persisted one).
  EXPECT_NEAR(config::load_model(model).params.wf(0), other.default_model().params.wf(0), 1e-12);
  // Same scaling as the config: not a word about it.
  fs::remove(model);
  config::save_model_atomic(model, cfg.cycle.controller.fnn.default_model());
  DaemonProcess again(args(write_config(base_config()), 1.0), dir_ / "again.log");
  EXPECT_EQ(again.wait_exit(15.0), 0) << again.output();
  EXPECT_EQ(again.output().find("keeps its learned scaling"), std::string::npos) << again.output();
}

// kill -9 mid-save leaves model.txt.tmp.<pid>: the next start removes those of gone processes.
TEST_F(DaemonIntegration, TempFilesOfKilledSavesAreRemovedAtStart) {
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ::waitpid(gone, nullptr, 0);
  const fs::path stale = dir_ / "state" / ("model.txt.tmp." + std::to_string(gone));
  std::ofstream(stale) << "half a save";
  DaemonProcess d(args(write_config(base_config()), 1.0), dir_ / "out.log");
  EXPECT_EQ(d.wait_exit(15.0), 0) << d.output();
  EXPECT_FALSE(fs::exists(stale)) << d.output();
  EXPECT_NE(d.output().find("removed 1 temporary file(s) of killed saves"), std::string::npos) << d.output();
  for (const auto& e : fs::directory_iterator(dir_ / "state")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

struct BadConfig {
  const char* name;
  const char* from;
  const char* to;
  const char* message;
};

TEST_F(DaemonIntegration, EveryKindOfBadConfigExitsWithCode2BeforeTouchingTheHardware) {
  const BadConfig cases[] = {
      {"unknown", "  priority: 80", "  priorty: 80", "rt.priorty: unknown key (known here: "},
      {"type", "reference_n: 750", "reference_n: high", "controller.reference_n = high: must be a number"},
      {"range", "override_max_pct: 150", "override_max_pct: 300",
       "supervisor.override_max_pct = 300: must be in [0, 254]"},
      {"enum", "type: fnn", "type: neural", "controller.type = neural: must be one of {fnn, fuzzy, pi, constant, pi_gpm, mpc}"},
      {"sim_only", "type: fnn", "type: pi_gpm", "controller.type = pi_gpm: pi_gpm is simulator only"},
      {"syntax", "loop:", "loop: [", "cncfnnd.yaml:"},
      {"scenario", "scenario: \"default\"", "scenario: nowhere.yaml", "nowhere.yaml: cannot open file for reading"},
      {"tooth_period", "spindle_rpm: 1200", "spindle_rpm: 1000", "must match the simulated machine (1200 rpm"},
  };
  for (const auto& c : cases) {
    const fs::path cfg = write_config(replace_once(base_config(), c.from, c.to));
    DaemonProcess d(args(cfg), dir_ / (std::string("bad-") + c.name + ".log"));
    EXPECT_EQ(d.wait_exit(10.0), 2) << c.name << "\n" << d.output();
    const std::string out = d.output();
    EXPECT_NE(out.find(c.message), std::string::npos) << c.name << "\n" << out;
    EXPECT_EQ(out.find("backends active"), std::string::npos) << c.name;
  }
  DaemonProcess d(args(dir_ / "does-not-exist.yaml"), dir_ / "bad-nofile.log");
  EXPECT_EQ(d.wait_exit(10.0), 2);
}

TEST_F(DaemonIntegration, SupervisorReactsEndToEndToStaleNanRailAndOverload) {
  std::string cfg = base_config();
  // Tool in the material from about 6.5 s (15 mm of air at 140 mm/min); one
  // fault window each while cutting, then recovery.
  cfg = replace_once(cfg, "  faults: []",
                     "  faults:\n"
                     "    - {kind: stale, start_s: 7.5, duration_s: 0.3, value: 0}\n"
                     "    - {kind: nan, start_s: 8.5, duration_s: 0.3, value: 0}\n"
                     "    - {kind: rail, start_s: 9.5, duration_s: 0.3, value: 0}\n"
                     "    - {kind: force_scale, start_s: 10.5, duration_s: 0.5, value: 3}");
  LcmCapture cap(capture_url_);
  DaemonProcess d(args(write_config(cfg), 12.0), dir_ / "out.log");
  ASSERT_EQ(d.wait_exit(30.0), 0) << d.output();
  sleep_s(0.2);
  // Every reaction is an event: logged by the daemon (authoritative) and
  // published on CNCFNN_EVENT (UDP: best effort).
  std::map<std::string, int> logged;
  std::istringstream log(d.output());
  int logged_total = 0;
  for (std::string line; std::getline(log, line);) {
    const auto at = line.find("event ");
    if (at == std::string::npos) continue;
    const auto end = line.find(' ', at + 6);
    logged[line.substr(at + 6, end - at - 6)]++;
    ++logged_total;
  }
  EXPECT_EQ(logged["sensor_stale"], 1) << d.output();
  EXPECT_EQ(logged["sensor_not_finite"], 1) << d.output();
  EXPECT_EQ(logged["sensor_rail"], 1) << d.output();
  EXPECT_EQ(logged["overload"], 1) << d.output();
  EXPECT_EQ(logged["overload_feed_hold"], 1) << d.output();
  EXPECT_GE(logged["fault_recovered"], 3) << d.output();
  std::map<std::string, int> kinds;
  for (const auto& e : cap.events()) {
    kinds[e.kind]++;
    EXPECT_GE(static_cast<int>(e.count), kinds[e.kind]) << e.kind;  // counted per kind (none lost: equal)
  }
  int received = 0;
  for (const auto& [kind, n] : kinds) {
    EXPECT_LE(n, logged[kind]) << kind;
    received += n;
  }
  EXPECT_GE(received, logged_total * 9 / 10);

  // During each sensor fault the override never rises; overload cuts to FMIN at once.
  const auto st = cap.status_in_cycle_order();
  ASSERT_FALSE(st.empty());
  int prev = -1;
  bool in_fault = false;
  bool overload_seen = false;
  for (const auto& s : st) {
    const bool fault = s.msg.mode == static_cast<int8_t>(core::SupervisorMode::kSensorFault);
    if (fault && in_fault) {
      ASSERT_LE(s.msg.override_cmd_pct, prev);
    }
    in_fault = fault;
    prev = s.msg.override_cmd_pct;
    if (s.msg.mode == static_cast<int8_t>(core::SupervisorMode::kOverload) && !overload_seen) {
      overload_seen = true;
      EXPECT_EQ(s.msg.override_cmd_pct, 40);
    }
    if (fault) {
      EXPECT_FALSE(s.msg.learning);
    }
  }
  EXPECT_TRUE(overload_seen);
  EXPECT_TRUE(st.back().msg.feed_hold);  // overload persisted: latched feed hold
}

TEST_F(DaemonIntegration, KillDashNineDuringModelSavesAlwaysLeavesALoadableModel) {
  std::string cfg = base_config();
  cfg = replace_once(cfg, "  model_period_s: 1 ", "  model_period_s: 0.01 ");
  cfg = replace_once(cfg, "  save_period_s: 60", "  save_period_s: 0.01");  // a save every snapshot
  const fs::path config = write_config(cfg);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> after(0.3, 1.2);
  int saves_seen = 0;
  for (int i = 0; i < 6; ++i) {
    DaemonProcess d(args(config), dir_ / ("kill-" + std::to_string(i) + ".log"));
    ASSERT_TRUE(d.wait_for_output("model saved", 10.0)) << d.output();
    sleep_s(after(rng));
    d.signal(SIGKILL);
    ASSERT_EQ(d.wait_exit(5.0), 128 + SIGKILL);
    std::istringstream out(d.output());
    for (std::string line; std::getline(out, line);) saves_seen += line.find("model saved") != std::string::npos;
    EXPECT_NO_THROW((void)config::load_model(dir_ / "state" / "model.txt")) << "after kill " << i;
  }
  EXPECT_GT(saves_seen, 50);
}

TEST_F(DaemonIntegration, NotifiesSystemdReadyWatchdogStatusAndStopping) {
  const std::string sock_path = (dir_ / "notify.sock").string();
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  sock_path.copy(addr.sun_path, sizeof(addr.sun_path) - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  // Read while the daemon runs, as systemd does: a unix datagram queue holds
  // only a few messages and a full one would block the sender.
  std::map<std::string, int> seen;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    char buf[1024];
    while (!done.load()) {
      const ssize_t n = recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      const std::string m(buf, static_cast<std::size_t>(n));
      for (const char* k : {"READY=1", "WATCHDOG=1", "STATUS=", "STOPPING=1"}) seen[k] += m.find(k) != std::string::npos;
    }
  });
  DaemonProcess d(args(write_config(base_config()), 2.0), dir_ / "out.log",
                  {"NOTIFY_SOCKET=" + sock_path, "WATCHDOG_USEC=200000"});
  EXPECT_EQ(d.wait_exit(15.0), 0) << d.output();
  sleep_s(0.1);
  done = true;
  reader.join();
  close(fd);
  EXPECT_EQ(seen["READY=1"], 1);
  EXPECT_GE(seen["WATCHDOG=1"], 15);  // every 100 ms for 2 s
  EXPECT_GE(seen["STATUS="], 2);
  EXPECT_EQ(seen["STOPPING=1"], 1);
}

struct CtlResult {
  int exit_code = -1;
  std::string out;
};

// Runs the real client, as an operator would.
CtlResult cncfnnctl(const fs::path& socket, const std::string& request, const fs::path& out_file) {
  const std::string cmd = std::string(CNCFNNCTL_PATH) + " --socket '" + socket.string() + "' " + request + " > '" +
                          out_file.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  CtlResult r;
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(out_file);
  r.out.assign(std::istreambuf_iterator<char>(in), {});
  return r;
}

// Asks `status` every 0.2 s until the tool is in the cut and controlled (at
// most 20 s, or until the client fails); returns the last reply.
CtlResult status_once_controlling(const fs::path& socket, const fs::path& out_file) {
  const auto t0 = Clock::now();
  CtlResult st;
  do {
    sleep_s(0.2);
    st = cncfnnctl(socket, "status", out_file);
  } while (st.exit_code == 0 && st.out.find("\"mode\":\"control\"") == std::string::npos &&
           Clock::now() - t0 < std::chrono::seconds(20));
  return st;
}

TEST_F(DaemonIntegration, OperatorSwitchesAdaptiveOffMidCutAndTheFeedRampsTo100WithoutFeedHold) {
  LcmCapture cap(capture_url_);
  ASSERT_TRUE(cap.good());
  DaemonProcess d(args(write_config(base_config())), dir_ / "out.log");
  ASSERT_TRUE(d.wait_for_output("control socket", 10.0)) << d.output();
  // The default place without systemd: the state directory (a path longer
  // than sun_path here, bound and reached through the directory's descriptor).
  const fs::path sock = dir_ / "state" / "control.sock";
  const fs::path out = dir_ / "ctl.txt";
  CtlResult st = status_once_controlling(sock, out);
  ASSERT_NE(st.out.find("\"mode\":\"control\""), std::string::npos) << st.out << d.output();
  EXPECT_NE(st.out.find("\"adaptive\":true"), std::string::npos) << st.out;
  sleep_s(1.0);

  const CtlResult off = cncfnnctl(sock, "disable", out);
  EXPECT_EQ(off.exit_code, 0) << off.out;
  sleep_s(1.5);
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"adaptive\":false"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"override_cmd_pct\":100,"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"feed_hold\":false"), std::string::npos) << st.out;

  const CtlResult high = cncfnnctl(sock, "reference 5000", out);
  EXPECT_EQ(high.exit_code, 1);
  EXPECT_NE(high.out.find("reference = 5000: must be in ("), std::string::npos) << high.out;
  const CtlResult bad = cncfnnctl(sock, "reference lots", out);
  EXPECT_EQ(bad.exit_code, 2) << bad.out;  // usage: the client's own parser
  EXPECT_EQ(cncfnnctl(sock, "reference 600", out).exit_code, 0);

  // A command over LCM (unauthenticated multicast) changes nothing: the
  // daemon subscribes to no channel at all.
  {
    lcm::LCM sender(url_);
    ASSERT_TRUE(sender.good());
    const std::string enable = "enable\n";
    for (const char* ch : {"CNCFNN_CONTROL", "CNCFNN_COMMAND", "CNCFNN_STATUS", "CNCFNN_EVENT", "CNCFNN_TRACE"}) {
      for (int i = 0; i < 5; ++i) sender.publish(ch, enable.data(), static_cast<unsigned>(enable.size()));
    }
  }
  sleep_s(0.5);
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"adaptive\":false"), std::string::npos) << "an LCM message switched it on: " << st.out;
  EXPECT_NE(st.out.find("\"reference_n\":600.0"), std::string::npos) << st.out;

  EXPECT_EQ(cncfnnctl(sock, "enable", out).exit_code, 0);
  sleep_s(0.5);
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"adaptive\":true"), std::string::npos) << st.out;
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait_exit(10.0), 0) << d.output();
  EXPECT_FALSE(fs::exists(sock));
  EXPECT_NE(d.output().find("control: adaptive off"), std::string::npos) << d.output();

  // On the wire: after the switch-off, no feed hold and no override step
  // beyond the rise slew (200 %/s: 0.2 % per 1 ms cycle, plus the 1 % quantum).
  const auto recs = cap.status_in_cycle_order();
  ASSERT_GT(recs.size(), 1000u);
  bool seen_off = false;
  for (std::size_t i = 1; i < recs.size(); ++i) {
    const auto& a = recs[i - 1].msg;
    const auto& b = recs[i].msg;
    if (!b.adaptive) seen_off = true;
    if (!seen_off || b.adaptive) continue;
    EXPECT_FALSE(b.feed_hold) << "cycle " << b.cycle;
    const double cycles = static_cast<double>(b.cycle - a.cycle);
    EXPECT_LE(std::abs(b.override_cmd_pct - a.override_cmd_pct), 0.2 * cycles + 1.0) << "cycle " << b.cycle;
  }
  EXPECT_TRUE(seen_off);
}

TEST_F(DaemonIntegration, TeachInSetsTheReferenceToTheLargestForceOfTheCutAtTheProgrammedFeed) {
  LcmCapture cap(capture_url_);
  ASSERT_TRUE(cap.good());
  DaemonProcess d(args(write_config(base_config())), dir_ / "out.log");
  ASSERT_TRUE(d.wait_for_output("control socket", 10.0)) << d.output();
  const fs::path sock = dir_ / "state" / "control.sock";
  const fs::path out = dir_ / "ctl.txt";
  CtlResult st = status_once_controlling(sock, out);
  ASSERT_NE(st.out.find("\"mode\":\"control\""), std::string::npos) << st.out << d.output();
  EXPECT_EQ(cncfnnctl(sock, "teach-in stop", out).exit_code, 1);  // none running
  const CtlResult start = cncfnnctl(sock, "teach-in start", out);
  ASSERT_EQ(start.exit_code, 0) << start.out;
  sleep_s(3.0);
  const CtlResult stop = cncfnnctl(sock, "teach-in stop", out);
  ASSERT_EQ(stop.exit_code, 0) << stop.out << d.output();
  const auto at = stop.out.find("reference ");
  ASSERT_NE(at, std::string::npos) << stop.out;
  const double taught = std::stod(stop.out.substr(at + 10));
  sleep_s(0.5);
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"adaptive\":true"), std::string::npos) << st.out;
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait_exit(10.0), 0) << d.output();
  // The known cut: the largest conditioned force on the trace while adaptive
  // was off and the CNC ran 100 % in the cut (teach_in.fraction is 1).
  double peak = 0.0;
  int taught_cycles = 0;
  for (const auto& r : cap.status_in_cycle_order()) {
    const auto& m = r.msg;
    if (!m.adaptive && m.override_applied_pct == 100 && m.cycle_running &&
        m.mode == static_cast<int8_t>(core::SupervisorMode::kControl)) {
      peak = std::max(peak, m.force_n);
      ++taught_cycles;
    }
  }
  ASSERT_GT(taught_cycles, 1000) << d.output();
  EXPECT_NEAR(taught / peak, 1.0, 0.02) << "taught " << taught << " N, trace peak " << peak << " N";
  // Stored for the program's tool (the simulated CNC's T word is 1).
  EXPECT_NE(stop.out.find("stored for tool 1"), std::string::npos) << stop.out;
  const std::string table = read_text((dir_ / "state" / "tools.yaml").string());
  EXPECT_NE(table.find("{number: 1, reference_n: "), std::string::npos) << table;
}

// A tool change mid-program (the operator's `tool T`, then back to the CNC's
// T1): the tool table's reference, FMIN, teeth and learned model apply
// without a restart; each tool's model is saved to its own file and comes
// back with what it had learned.
TEST_F(DaemonIntegration, AToolChangeSwitchesReferenceLimitsTeethAndModelFromTheToolTableWithoutARestart) {
  std::ofstream(dir_ / "state" / "tools.yaml")
      << "tools:\n  - {number: 1, reference_n: 450}\n"  // reachable: T1 regulates (and learns)
         "  - {number: 7, reference_n: 250, override_min_pct: 80, teeth: 3, model: model-t7.txt}\n";
  LcmCapture cap(capture_url_);
  ASSERT_TRUE(cap.good());
  DaemonProcess d(args(write_config(base_config())), dir_ / "out.log");
  ASSERT_TRUE(d.wait_for_output("control socket", 10.0)) << d.output();
  const fs::path sock = dir_ / "state" / "control.sock";
  const fs::path out = dir_ / "ctl.txt";
  ASSERT_TRUE(d.wait_for_output("tool 1: reference 450 N", 5.0)) << d.output();  // the CNC's T1
  CtlResult st = status_once_controlling(sock, out);
  EXPECT_NE(st.out.find("\"reference_n\":450.0"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"model\":\"model.txt\""), std::string::npos) << st.out;
  sleep_s(2.0);  // T1 learns
  const CtlResult t7 = cncfnnctl(sock, "tool 7", out);
  ASSERT_EQ(t7.exit_code, 0) << t7.out;
  EXPECT_NE(t7.out.find("tool 7: reference 250 N, FMIN 80 %, FMAX 150 %, 3 teeth, model model-t7.txt (new: the default "
                        "model) (tool table)"),
            std::string::npos)
      << t7.out;
  ASSERT_TRUE(d.wait_for_output("model-t7.txt live; the previous tool's model saved to", 2.0)) << d.output();
  // T1's learning saved to its file at the change.
  const std::uint64_t t1_at_change = config::load_model((dir_ / "state" / "model.txt").string()).learner.updates;
  EXPECT_GT(t1_at_change, 0u);
  sleep_s(2.5);  // T7 cuts and learns with its own rules
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"tool\":7"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"reference_n\":250.0"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"fmin_pct\":80,\"fmax_pct\":150,\"teeth\":3,\"model\":\"model-t7.txt\""),
            std::string::npos)
      << st.out;
  const CtlResult t9 = cncfnnctl(sock, "tool 9", out);  // not in the table: the config's settings, T7's model stays
  EXPECT_NE(t9.out.find("tool 9 is not in the tool table, the config's settings: reference 750 N"), std::string::npos)
      << t9.out;
  ASSERT_TRUE(d.wait_for_output("model.txt live; the previous tool's model saved to", 2.0)) << d.output();
  EXPECT_EQ(cncfnnctl(sock, "tool 0", out).exit_code, 0);  // back to the CNC's tool: T1, the shared model file
  sleep_s(0.5);
  st = cncfnnctl(sock, "status", out);
  EXPECT_NE(st.out.find("\"tool\":1"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"reference_n\":450.0"), std::string::npos) << st.out;
  EXPECT_NE(st.out.find("\"fmin_pct\":40,\"fmax_pct\":150,\"teeth\":2,\"model\":\"model.txt\""),
            std::string::npos)
      << st.out;
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait_exit(10.0), 0) << d.output();
  EXPECT_NE(d.output().find("model saved to " + (dir_ / "state" / "model.txt").string()), std::string::npos)
      << d.output();
  // T1's model came back from its file at `tool 9` exactly as T1 left it: nothing of T7's
  // time (periodic saves included) was written to T1's file.
  const auto at = t9.out.find("model model.txt (");
  ASSERT_NE(at, std::string::npos) << t9.out;
  EXPECT_EQ(std::stoull(t9.out.substr(at + 17)), t1_at_change) << t9.out;
  // T7's own file holds T7's model: the default model plus what T7 learned at its FMIN
  // (little: steps the CNC did not carry out are not credited), not T1's.
  const core::FnnModel t7_model = config::load_model((dir_ / "state" / "model-t7.txt").string());
  EXPECT_LT(t7_model.learner.updates, t1_at_change);
  const core::FnnModel t1_model = config::load_model((dir_ / "state" / "model.txt").string());
  EXPECT_GE(t1_model.learner.updates, t1_at_change);  // and T1 learned on from there
  // While T7 cut, its FMIN held: a 250 N reference asks for less feed than 80 %.
  int controlled = 0;
  int at_fmin = 0;
  for (const auto& r : cap.status_in_cycle_order()) {
    const auto& m = r.msg;
    if (m.reference_n != 250.0 || m.mode != static_cast<int8_t>(core::SupervisorMode::kControl)) continue;
    ++controlled;
    EXPECT_GE(m.override_cmd_pct, 80) << "cycle " << m.cycle;
    at_fmin += m.override_cmd_pct == 80 ? 1 : 0;
  }
  EXPECT_GT(controlled, 1000);
  EXPECT_GT(at_fmin, controlled / 2) << "the reference should drive T7 to its FMIN";
  // A broken table stops the start before the hardware, naming the line.
  std::ofstream(dir_ / "state" / "tools.yaml") << "tools:\n  - {number: 1, reference_n: lots}\n";
  DaemonProcess bad(args(write_config(base_config())), dir_ / "bad.log");
  EXPECT_EQ(bad.wait_exit(10.0), 2) << bad.output();
  EXPECT_NE(bad.output().find("tools.yaml:2:"), std::string::npos) << bad.output();
  EXPECT_EQ(bad.output().find("backends active"), std::string::npos) << bad.output();
}

}  // namespace
}  // namespace cncfnn::test
