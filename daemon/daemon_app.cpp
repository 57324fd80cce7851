#include "daemon/daemon_app.hpp"

#include <signal.h>
#include <spdlog/async.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "config/config_error.hpp"
#include "config/model_store.hpp"
#include "core/fnn_feed_controller.hpp"
#include "core/safety_supervisor.hpp"
#include "control/operator_request.hpp"
#include "daemon/bounded_stop.hpp"
#include "daemon/control_server.hpp"
#include "daemon/daemon_cycle.hpp"
#include "daemon/lcm_publisher.hpp"
#include "daemon/model_exchange.hpp"
#include "daemon/model_mailbox.hpp"
#include "daemon/model_persistence.hpp"
#include "hal/monotonic_clock.hpp"
#include "daemon/rt_loop.hpp"
#include "daemon/sd_notifier.hpp"
#include "daemon/service_loop.hpp"
#include "daemon/signal_policy.hpp"
#include "daemon/start_plan.hpp"
#include "daemon/state_directory.hpp"
#include "daemon/tool_models.hpp"
#include "daemon/tool_table.hpp"
#include "daemon/backend_factory.hpp"

namespace cncfnn::daemon {

namespace {

std::shared_ptr<spdlog::logger> make_logger(const std::string& level) {
  // The logging thread is created from the (already SCHED_OTHER) main thread
  // and sets itself to SCHED_OTHER too: it must never compete with the loop.
  spdlog::init_thread_pool(8192, 1, [] {
    (void)make_thread_normal();
    (void)set_thread_name(kLogThreadName);
  });
  auto sink = std::make_shared<spdlog::sinks::stdout_sink_mt>();
  auto logger = std::make_shared<spdlog::async_logger>("cncfnnd", sink, spdlog::thread_pool(),
                                                       spdlog::async_overflow_policy::overrun_oldest);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%l] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::warn);
  return logger;
}

void write_latency_report(const std::string& path, const RtLoop& loop, const RtReport& rt) {
  const LatencyHistogram& h = loop.latency();
  std::ofstream out(path);
  out << "cycles " << loop.cycles() << "\n"
      << "period_us " << loop.period_ns() / 1000 << "\n"
      << "fifo " << (rt.fifo ? 1 : 0) << "\n"
      << "p50_us " << h.percentile_us(0.5) << "\n"
      << "p99_us " << h.percentile_us(0.99) << "\n"
      << "p999_us " << h.percentile_us(0.999) << "\n"
      << "max_us " << static_cast<double>(h.max_ns()) / 1000.0 << "\n"
      << "overruns " << loop.overruns() << "\n";
  out << "histogram_us_count";
  for (std::size_t us = 0; us < LatencyHistogram::kBins; ++us) {
    if (h.bin(us) != 0) out << " " << us << ":" << h.bin(us);
  }
  out << " overflow:" << h.overflow() << "\n";
}

// The persisted model into the FNN (a bad or foreign file is kept aside and
// the default model starts), the last-good checkpoint, and the mailbox the
// real-time side hands snapshots through. Nothing for other controllers.
struct ModelSide {
  std::unique_ptr<ModelMailbox> mailbox;
  std::unique_ptr<ModelExchange> exchange;  // a tool change's model into the loop
  std::unique_ptr<ToolModels> models;       // which file the live model is saved to
};

std::string fmt_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.6g}", i == 0 ? "" : ", ", v(i));
  return s + "]";
}

ModelSide prepare_model(core::FnnFeedController* fnn, const std::filesystem::path& model_path,
                        const std::filesystem::path& state_dir,
                        spdlog::logger& log) {
  ModelSide side;
  if (fnn == nullptr) return side;
  const WarmStartResult warm = load_warm_start(model_path, fnn->network().shape());
  if (warm.model) {
    const core::FnnParams config_params = fnn->network().params();  // the config's default model
    try {
      fnn->load_model(*warm.model);
      log.info("{}", warm.message);
      // The scaling factors (layers B and G) are learned: the persisted ones
      // are kept, as every learned parameter is (docs/daemon.md, "Model file").
      // Said at start, so that a changed error_range_n or output_gain_pct in
      // the config does not go unnoticed.
      const core::FnnParams& p = warm.model->params;
      if (!p.wa.isApprox(config_params.wa, 1e-9) || !p.wf.isApprox(config_params.wf, 1e-9)) {
        log.warn("persisted model {} keeps its learned scaling (input gains {}, output gains {}); the config's "
                 "would be {} and {}: to start from the config's, move the model file away",
                 model_path.string(), fmt_vector(p.wa), fmt_vector(p.wf), fmt_vector(config_params.wa),
                 fmt_vector(config_params.wf));
      }
    } catch (const std::exception& e) {
      // Shape and values were checked by the warm start; still never let the next save overwrite it.
      log.warn("persisted model {} does not fit this controller ({}); {}; starting from the default model",
               model_path.string(), e.what(), keep_aside(model_path).message);
    }
  } else if (warm.rejected) {
    log.warn("{}", warm.message);
  } else {
    log.info("{}", warm.message);
  }
  fnn->checkpoint();
  const core::FnnModel m = fnn->model();
  ModelSnapshot like;
  like.params = m.params;
  like.learner = m.learner;
  like.covariance = m.covariance.at(0);
  like.we_initial = m.we_initial;
  side.mailbox = std::make_unique<ModelMailbox>(like);
  side.exchange = std::make_unique<ModelExchange>(like);
  side.models = std::make_unique<ToolModels>(*side.exchange, *fnn, state_dir, model_path, log);
  return side;
}

// Starts the real-time thread; logs what real time it got. False: refused.
bool start_loop(RtLoop& loop, const DaemonConfig& cfg, const RtReport& process_rt, RtReport& thread_report,
                spdlog::logger& log) {
  try {
    thread_report = loop.start();
  } catch (const RtUnavailable& e) {
    log.error("{}", e.what());
    return false;
  }
  thread_report.memory_locked = process_rt.memory_locked;
  const std::string problems = process_rt.problems +
                               (process_rt.problems.empty() || thread_report.problems.empty() ? "" : "; ") +
                               thread_report.problems;
  if (cfg.rt.enabled && !problems.empty()) {
    log.warn("real-time scheduling not fully permitted, running anyway without it: {}", problems);
  } else if (cfg.rt.enabled) {
    log.info("real time: SCHED_FIFO priority {}, memory locked, cpu {}", cfg.rt.priority, cfg.rt.cpu);
  }
  return true;
}

// The safe stop, bounded by shutdown.timeout_s (hard stop, then the end of
// the loop); the service duties go on meanwhile. Returns false when the loop
// is stuck: its objects cannot be freed under it, nor the live model read.
bool stop_safely(RtLoop& loop, ServiceLoop& service, const DaemonConfig& cfg, spdlog::logger& log) {
  const int sig = service.stop_signal();
  const std::string why = sig > 0 ? std::string(signal_name(sig)) : std::string("run time over");
  const control::ShutdownSettings& sd = cfg.cycle.shutdown;
  log.info("{}: bringing the cut to a safe state (ramp to {}%{}, within {} s), then saving the model", why,
           sd.target_pct, sd.feed_hold ? " and feed hold" : "", sd.timeout_s);
  loop.request_stop();
  const StopEnd end = await_stop(loop, hal::monotonic_ns(), stop_bound(sd), [&] { service.tick(); });
  if (end == StopEnd::kStuck) {
    log.error("the real-time thread did not end within shutdown.timeout_s = {} s + 1 s; exiting without the "
              "final save", sd.timeout_s);
    return false;
  }
  if (end != StopEnd::kRamped) {
    log.error("the stop ramp did not reach the safe state within shutdown.timeout_s = {} s: feed hold commanded "
              "at once ({})", sd.timeout_s, to_string(end));
  }
  service.drain_after_stop();
  return true;
}

int save_final_model(core::FnnFeedController* fnn, ToolModels* models, spdlog::logger& log) {
  if (fnn == nullptr || models == nullptr) return kExitOk;
  models->finish();  // an offered model not yet taken goes back; a swap made is finished
  const std::filesystem::path& model_path = models->live_file();
  try {
    config::save_model_atomic(model_path, fnn->model());
    log.info("model saved to {}", model_path.string());
    return kExitOk;
  } catch (const std::exception& ex) {
    log.error("final model save failed (exit code {}): {}", kExitSaveFailed, ex.what());
    return kExitSaveFailed;
  }
}

int run(const DaemonConfig& cfg, const DaemonOptions& opt, spdlog::logger& log) {
  const std::string state_dir = opt.state_dir.value_or(cfg.state.directory);
  const std::filesystem::path model_path = std::filesystem::path(state_dir) / cfg.state.model_file;
  const control::ControlCycleConfig& cc = cfg.cycle;

  // 1. Everything that can fail on bad input, before any hardware is touched:
  // the config (the same checks as --check-config), then the state directory.
  StartPlan plan = plan_start(cfg);
  std::unique_ptr<core::FeedController> controller = std::move(plan.controller);
  check_state_directory_writable(state_dir);
  const StateDirectoryLock state_lock(state_dir);
  const std::filesystem::path tools_file = std::filesystem::path(state_dir) / "tools.yaml";
  const ToolLimits tool_limits{control::reference_range(cc), cc.supervisor.override_min_pct,
                               cc.supervisor.override_max_pct};
  ToolTable tools = ToolTable::load(tools_file, tool_limits);  // a bad file: exit 2 before the hardware, naming the line
  log.info("tool table {}: {} tool(s){}", tools_file.string(), tools.size(),
           std::filesystem::exists(tools_file) ? "" : " (no file yet: teach-in writes it)");
  auto* fnn = dynamic_cast<core::FnnFeedController*>(controller.get());
  ModelSide model = prepare_model(fnn, model_path, state_dir, log);
  const TelemetryConfig& t = cfg.telemetry;
  LcmPublisher lcm(t.lcm_url,
                   LcmChannels{t.status_channel, t.event_channel, t.model_channel, t.trace_channel, t.health_channel},
                   TelemetryRates{t.status_decimation, t.trace_batch});

  // 2. Real time for the process, then the hardware.
  RtReport rt_report;
  apply_process_rt(cfg.rt, rt_report);
  if (cfg.rt.required && cfg.rt.lock_memory && !rt_report.memory_locked) {
    log.error("real time is required (rt.required: true) but not granted: {}", rt_report.problems);
    return kExitFailure;
  }
  std::optional<ControlServer> control_socket;
  if (cfg.control_socket.enabled) {
    control_socket.emplace(cfg.control_socket.path == "auto" ? default_control_socket(state_dir)
                                                           : std::filesystem::path(cfg.control_socket.path));
    log.info("control socket {} (cncfnnctl --socket {} status)", control_socket->path().string(),
             control_socket->path().string());
  }
  Backends hw = make_backends(plan.backends);
  SpscChannel<TelemetryRecord> telemetry(t.queue_capacity);
  SpscChannel<EventRecord> events(1024);
  SpscChannel<HealthRecord> health(16);
  SpscChannel<control::OperatorRequest> requests(16);
  DaemonCycle cycle(cfg, CycleWiring{*hw.force, *hw.cnc, *controller, fnn, telemetry, events, model.mailbox.get(),
                                     &health, &requests, model.exchange.get()});
  hw.force->activate();
  hw.cnc->activate();
  log.info("backends active: force_source={} cnc={}; controller={} reference={}N loop={}us controller_period={}us",
           hw.force_name, hw.cnc_name, control::to_string(cc.controller.kind), cc.controller.reference_n,
           cc.loop_period_us, cc.controller.period_us);
  RtLoop loop(cfg.rt, cc.loop_period_us * 1000, cycle);
  RtReport thread_report;
  if (!start_loop(loop, cfg, rt_report, thread_report, log)) {
    hw.cnc->deactivate();
    hw.force->deactivate();
    return kExitFailure;
  }
  SdNotifier notifier;
  notifier.ready("running");

  // 3. Service loop until a stop signal or the run time; then the bounded safe stop.
  const std::int64_t t_start = hal::monotonic_ns();
  sim::EmbeddedMachine* machine = hw.machine.get();
  ServiceLoop service(cfg,
                      ServiceWiring{telemetry, events, health, model.mailbox.get(), model.models.get(),
                                    lcm, notifier, loop, [machine] { if (machine) machine->service(); }, log,
                                    control_socket ? &*control_socket : nullptr, &requests,
                                    control::reference_range(cc), tools_file, std::move(tools)},
                      t_start);
  while (!service.stop_requested()) {
    service.tick();
    if (opt.run_for_s && hal::monotonic_ns() - t_start >= static_cast<std::int64_t>(*opt.run_for_s * 1e9)) {
      service.request_stop();
    }
  }
  notifier.stopping();
  if (!stop_safely(loop, service, cfg, log)) {
    log.flush();
    std::_Exit(kExitFailure);  // the last periodic save stands
  }

  // 4. Safe state reached (or forced): release the hardware, persist the model.
  const bool safe = cycle.counters().safe.load();
  hw.cnc->deactivate();
  hw.force->deactivate();
  const int rc = save_final_model(fnn, model.models.get(), log);
  const LatencyHistogram& h = loop.latency();
  log.info("stopped {}: {} cycles, overruns {}, wake-up latency p50 {} us p99 {} us p99.9 {} us max {:.1f} us, "
           "telemetry drops {}, events {}, model reverts {}, lcm send failures {}",
           safe ? "in the safe state" : "(safe state not confirmed)", loop.cycles(), loop.overruns(),
           h.percentile_us(0.5), h.percentile_us(0.99), h.percentile_us(0.999),
           static_cast<double>(h.max_ns()) / 1000.0, telemetry.dropped(), service.events_seen(),
           cycle.counters().reverts.load(), lcm.failures());
  if (opt.latency_report) write_latency_report(*opt.latency_report, loop, thread_report);
  return rc;
}

}  // namespace

int run_daemon(const DaemonConfig& config, const DaemonOptions& options) {
  auto logger = make_logger(config.log_level);
  int rc = kExitFailure;
  try {
    rc = run(config, options, *logger);
  } catch (const config::ConfigError& e) {
    logger->error("invalid configuration: {}", e.what());
    rc = kExitConfig;
  } catch (const std::exception& e) {
    logger->error("start-up failed: {}", e.what());
    rc = kExitFailure;
  }
  logger->flush();
  spdlog::shutdown();
  return rc;
}

}  // namespace cncfnn::daemon
