#include "daemon/daemon_config.hpp"

#include <filesystem>
#include <optional>

#include "config/schema.hpp"
#include "config/yaml_reader.hpp"
#include "control/control_cycle_schema.hpp"

namespace cncfnn::daemon {

namespace {

using config::ConfigNode;
using config::field;
using config::Range;
using config::SchemaVisitor;
using config::section;

constexpr control::CycleSchemaOptions kDaemon{.simulator = false};

void rt_schema(SchemaVisitor& v, RtSettings& c) {
  field(v, {"enabled", "", "try SCHED_FIFO, mlockall and CPU affinity"}, c.enabled);
  field(v, {"required", "", "refuse to run without them"}, c.required);
  field(v, {"priority", "", "SCHED_FIFO priority"}, c.priority, 1, 99);
  field(v, {"cpu", "", "CPU of the loop thread, -1 = any"}, c.cpu, -1, 1023);
  field(v, {"lock_memory", "", "mlockall(MCL_CURRENT | MCL_FUTURE)"}, c.lock_memory);
  std::size_t kib = c.prefault_stack_bytes / 1024;
  field(v, {"prefault_stack_kib", "KiB", "stack touched before the loop starts"}, kib, 0, 8192);
  c.prefault_stack_bytes = kib * 1024;
}

void can_schema(SchemaVisitor& v, hal::SocketCanConfig& k) {
  field(v, {"interface", "", "network interface (docs/can-protocol.md)"}, k.interface);
  field(v, {"force_id", "", "force frame CAN ID"}, k.force_id, 0, 0x7FF, true);
  field(v, {"override_id", "", "override command CAN ID"}, k.override_id, 0, 0x7FF, true);
  field(v, {"status_id", "", "CNC status CAN ID"}, k.status_id, 0, 0x7FF, true);
  field(v, {"heartbeat_base_id", "", "heartbeat ID = base + node"}, k.heartbeat_base_id, 0, 0x7FF, true);
  field(v, {"daemon_node", "", "this node"}, k.daemon_node, 0, 127, true);
  field(v, {"dynamometer_node", "", "force node"}, k.dynamometer_node, 0, 127, true);
  field(v, {"gateway_node", "", "FANUC gateway node"}, k.gateway_node, 0, 127, true);
  field(v, {"force_timeout_us", "us", "no accepted force frame this long: stale"}, k.force_timeout_us, 1, 10'000'000);
  field(v, {"status_timeout_us", "us", "no accepted CNC status this long: stale"}, k.status_timeout_us, 1,
        10'000'000);
  field(v, {"heartbeat_timeout_us", "us", "node heartbeat missing: stale; 0 = not monitored"},
        k.heartbeat_timeout_us, 0, 10'000'000);
  field(v, {"heartbeat_period_us", "us", "the daemon's own heartbeat"}, k.heartbeat_period_us, 1, 10'000'000);
  field(v, {"max_counter_delta", "", "largest accepted counter step"}, k.max_counter_delta, 1, 15);
  field(v, {"max_frames_per_read", "", "drain budget per read()"}, k.max_frames_per_read, 1, 100'000);
}

void linuxcnc_schema(SchemaVisitor& v, hal::LinuxCncConfig& k) {
  field(v, {"component", "", "HAL component name: pins <component>.adaptive-feed, ... (docs/linuxcnc.md)"}, k.component);
  field(v, {"linear_units", "", "the INI's [TRAJ]LINEAR_UNITS: scales motion.current-vel and feed-upm to mm/min"},
        k.linear_units, {{"mm", hal::linuxcnc::LinearUnits::kMm}, {"inch", hal::linuxcnc::LinearUnits::kInch}});
  field(v, {"force_seq_timeout_us", "us",
            "force_source linuxcnc: <component>.force-seq unchanged this long = stale sensor; 0 = not watched"},
        k.force_seq_timeout_us, 0, hal::kMaxLinuxCncForceSeqTimeoutUs);
}

void comedi_schema(SchemaVisitor& v, hal::ComediConfig& k) {
  field(v, {"device", "", "comedi device file (docs/hardware.md)"}, k.device);
  field(v, {"subdevice", "", "analog input subdevice; -1 = the first AI subdevice"}, k.subdevice, -1, 255);
  field(v, {"channel_x", "", "AI channel of the x force; -1 = not wired (0 N)"}, k.channel[0], -1, 255);
  field(v, {"channel_y", "", "AI channel of the y force; -1 = not wired (0 N)"}, k.channel[1], -1, 255);
  field(v, {"channel_z", "", "AI channel of the z force; -1 = not wired (0 N)"}, k.channel[2], -1, 255);
  field(v, {"range", "", "range index of the channels (comedi_board_info lists them)"}, k.range, 0, 255);
  field(v, {"aref", "", "analog reference"}, k.aref,
        {{"ground", hal::ComediAnalogRef::kGround}, {"common", hal::ComediAnalogRef::kCommon},
         {"diff", hal::ComediAnalogRef::kDiff}});
  field(v, {"n_per_v_x", "N/V", "amplifier scale of x (sign turns the axis)"}, k.n_per_v[0], Range::closed(-1e6, 1e6));
  field(v, {"n_per_v_y", "N/V", "amplifier scale of y (sign turns the axis)"}, k.n_per_v[1], Range::closed(-1e6, 1e6));
  field(v, {"n_per_v_z", "N/V", "amplifier scale of z (sign turns the axis)"}, k.n_per_v[2], Range::closed(-1e6, 1e6));
  field(v, {"scan_rate_hz", "Hz", "scans of all channels per second (TRIG_TIMER)"}, k.scan_rate_hz,
        Range::closed(10.0, 200'000.0));
  field(v, {"stale_timeout_us", "us", "no new scan this long: stale"}, k.stale_timeout_us, 500, 1'000'000);
  field(v, {"buffer_kib", "KiB", "kernel acquisition buffer; 0 = the driver's default"}, k.buffer_kib, 0, 65'536);
  field(v, {"calibration", "", "use comedilib's calibration where the device has one"}, k.calibration);
}

std::string faults_yaml(const sim::EmulatedForceConfig& c) {
  static constexpr const char* kNames[] = {"stale", "flatline", "rail", "wrong_channel", "nan", "force_scale"};
  if (c.fault_count == 0) return " []";
  std::string t;
  for (std::size_t i = 0; i < c.fault_count; ++i) {
    const sim::FaultWindow& f = c.faults[i];
    t += "\n  - {kind: " + std::string(kNames[static_cast<int>(f.kind)]) +
         ", start_s: " + config::format_number(f.start_s) + ", duration_s: " + config::format_number(f.duration_s) +
         ", value: " + config::format_number(f.value) + "}";
  }
  return t;
}

void read_faults(ConfigNode& parent, std::string_view key, sim::EmulatedForceConfig& c) {
  auto faults = parent.children(key, 0, sim::kMaxFaultWindows);
  c.fault_count = faults.size();
  for (std::size_t i = 0; i < faults.size(); ++i) {
    sim::FaultWindow& f = c.faults[i];
    f.kind = faults[i].get_enum<sim::InjectedFault>("kind", {{"stale", sim::InjectedFault::kStale},
                                                             {"flatline", sim::InjectedFault::kFlatline},
                                                             {"rail", sim::InjectedFault::kRail},
                                                             {"wrong_channel", sim::InjectedFault::kWrongChannel},
                                                             {"nan", sim::InjectedFault::kNotFinite},
                                                             {"force_scale", sim::InjectedFault::kForceScale}});
    f.start_s = faults[i].get<double>("start_s", 0.0, 1e6);
    f.duration_s = faults[i].get<double>("duration_s", Range::open_closed(0.0, 1e6));
    f.value = faults[i].get_or<double>("value", 1.0, 0.0, 1000.0);  // force_scale factor
  }
}

void simulation_schema(SchemaVisitor& v, SimulationConfig& c) {
  field(v, {"scenario", "", "\"default\" (the paper's set-up) or a scenario file, relative to this file"},
        c.scenario);
  field(v, {"seed", "", "noise seed"}, c.seed, 0, 4'294'967'295LL);
  field(v, {"repeat", "", "start the program again when it completes"}, c.repeat);
  field(v, {"restart_pause_s", "s", "pause before the repeat"}, c.restart_pause_s, Range::closed(0.0, 60.0));
  config::CustomField faults{
      "list of {kind: stale|flatline|rail|wrong_channel|nan|force_scale, start_s, duration_s, value}",
      [&c](ConfigNode& n, std::string_view key) { read_faults(n, key, c.injection); },
      [&c] { return faults_yaml(c.injection); }};
  v.custom({"faults", "", "injected sensor faults of the emulated backend"}, faults);
}

void telemetry_schema(SchemaVisitor& v, TelemetryConfig& c) {
  field(v, {"lcm_url", "", "LCM provider"}, c.lcm_url);
  field(v, {"status_channel", "", "decimated status (lcm-spy)"}, c.status_channel);
  field(v, {"event_channel", "", "supervisor and daemon events"}, c.event_channel);
  field(v, {"model_channel", "", "model snapshots"}, c.model_channel);
  field(v, {"trace_channel", "", "every cycle, trace_batch per message"}, c.trace_channel);
  field(v, {"health_channel", "", "every counter once a second (health_t)"}, c.health_channel);
  field(v, {"status_decimation", "cycles", "status every n-th cycle"}, c.status_decimation, 1, 100'000);
  field(v, {"trace_batch", "cycles", "per trace message (one UDP datagram)"}, c.trace_batch, 1, kMaxTraceBatch);
  field(v, {"model_period_s", "s", "model snapshot period"}, c.model_period_s, Range::open_closed(0.0, 3600.0));
  field(v, {"queue_capacity", "records", "RT -> publisher queue"}, c.queue_capacity, 16, 1'000'000);
}

void state_schema(SchemaVisitor& v, StateConfig& c) {
  field(v, {"directory", "", "systemd StateDirectory; --state-dir overrides"}, c.directory);
  field(v, {"model_file", "", "file name in the directory (tools with their own `model` in tools.yaml use theirs)"}, c.model_file);
  field(v, {"save_period_s", "s", "periodic atomic save while running"}, c.save_period_s,
        Range::open_closed(0.0, 86'400.0));
}

// The whole file, in the order cncfnnd.yaml and --print-config show it.
void daemon_schema(SchemaVisitor& v, DaemonConfig& c) {
  control::cycle_schema(v, c.cycle, kDaemon);
  section(v, "rt", "real-time scheduling (docs/rt-guide.md)", [&] { rt_schema(v, c.rt); });
  section(v, "hal", "", [&] {
    field(v, {"force_source", "", "where the force comes from"}, c.hal.force_source,
          {{"emulated", ForceBackend::kEmulated}, {"socketcan", ForceBackend::kSocketCan},
           {"linuxcnc", ForceBackend::kLinuxCnc}, {"comedi", ForceBackend::kComedi}});
    field(v, {"cnc", "", "where the override goes"}, c.hal.cnc,
          {{"sim_fanuc", CncBackend::kSimFanuc}, {"socketcan", CncBackend::kSocketCan}, {"linuxcnc", CncBackend::kLinuxCnc}});
    section(v, "can", "the socketcan backends", [&] { can_schema(v, c.hal.can); });
    section(v, "linuxcnc", "the linuxcnc CNC backend and force source", [&] { linuxcnc_schema(v, c.hal.linuxcnc); });
    section(v, "comedi", "the comedi force source (docs/hardware.md)", [&] { comedi_schema(v, c.hal.comedi); });
  });
  section(v, "simulation", "the machine behind the emulated and sim_fanuc backends",
          [&] { simulation_schema(v, c.simulation); });
  section(v, "telemetry", "LCM (docs/daemon.md)", [&] { telemetry_schema(v, c.telemetry); });
  section(v, "state", "model persistence", [&] { state_schema(v, c.state); });
  section(v, "control_socket", "the local control socket (docs/control.md, cncfnnctl)", [&] {
    field(v, {"enabled", "", "serve it"}, c.control_socket.enabled);
    field(v, {"path", "", "auto: $RUNTIME_DIRECTORY/control.sock, else <state directory>/control.sock"},
          c.control_socket.path);
  });
  section(v, "teach_in", "the reference from a cut at the programmed feed (cncfnnctl teach-in)", [&] {
    field(v, {"fraction", "", "reference = fraction x the cut's largest tooth-peak force"}, c.teach_in.fraction,
          Range::open_closed(0.0, 1.0));
    field(v, {"min_cut_s", "s", "cut at 100 % override needed"}, c.teach_in.min_cut_s, Range::open_closed(0.0, 600.0));
  });
  section(v, "logging", "", [&] {
    field(v, {"level", "", "spdlog level"}, c.log_level,
          {{"trace", std::string("trace")},
           {"debug", std::string("debug")},
           {"info", std::string("info")},
           {"warn", std::string("warn")},
           {"error", std::string("error")}});
  });
}

DaemonConfig read_all(config::YamlReader& reader) {
  DaemonConfig c;
  c.source_file = reader.file_name();
  ConfigNode root = reader.root();
  config::read_schema(root, [&](SchemaVisitor& v) { daemon_schema(v, c); });
  control::finish_cycle(root, c.cycle, kDaemon);

  // Cross checks of the daemon's own sections; rejected values hold their
  // (consistent) defaults here.
  auto node = [&root](std::initializer_list<std::string_view> path) -> std::optional<ConfigNode> {
    ConfigNode n = root;
    for (std::string_view s : path) {
      if (!n.has(s)) return std::nullopt;
      n = n.child(s);
    }
    return n;
  };
  if (c.rt.required && !c.rt.enabled) {
    if (auto rt = node({"rt"})) rt->fail("required", "cannot be true while rt.enabled is false");
  }
  if (auto can = node({"hal", "can"})) {
    for (const auto& problem : hal::validate(c.hal.can, "hal.can")) control::fail_at_key(*can, problem, "hal.can.");
  }
  if (auto lc = node({"hal", "linuxcnc"})) {
    for (const auto& problem : hal::validate(c.hal.linuxcnc, "hal.linuxcnc")) {
      control::fail_at_key(*lc, problem, "hal.linuxcnc.");
    }
  }
  if (auto cm = node({"hal", "comedi"})) {
    for (const auto& problem : hal::validate(c.hal.comedi, "hal.comedi")) control::fail_at_key(*cm, problem, "hal.comedi.");
  }
  if (c.state.model_file.find('/') != std::string::npos) {
    if (auto st = node({"state"})) st->fail("model_file", "must be a file name, not a path");
  }
  if (c.simulation.scenario != "default" && std::filesystem::path(c.simulation.scenario).is_relative()) {
    // Absolute, so that --print-config output loads the same file from anywhere.
    c.simulation.scenario =
        std::filesystem::absolute(std::filesystem::path(c.source_file).parent_path() / c.simulation.scenario)
            .lexically_normal()
            .string();
  }
  reader.finish();
  return c;
}

}  // namespace

DaemonConfig load_daemon_config(const std::string& path) {
  config::YamlReader reader = config::YamlReader::from_file(path);
  return read_all(reader);
}

DaemonConfig load_daemon_config_from_string(const std::string& text, const std::string& name) {
  config::YamlReader reader = config::YamlReader::from_string(text, name);
  return read_all(reader);
}

std::string daemon_config_to_yaml(const DaemonConfig& c) {
  DaemonConfig copy = c;
  return "# cncfnnd effective configuration: every key, defaults included (cncfnnd --print-config)\n" +
         config::schema_to_yaml([&](SchemaVisitor& v) { daemon_schema(v, copy); });
}

std::vector<config::SchemaRow> daemon_config_rows() {
  DaemonConfig defaults;
  return config::schema_rows([&](SchemaVisitor& v) { daemon_schema(v, defaults); });
}

std::string daemon_config_markdown() { return config::schema_markdown(daemon_config_rows()); }

}  // namespace cncfnn::daemon
