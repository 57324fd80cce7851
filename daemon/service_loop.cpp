#include "daemon/service_loop.hpp"

#include <signal.h>
#include <spdlog/fmt/fmt.h>

#include <string>

#include "config/model_store.hpp"
#include "core/fnn_model.hpp"
#include "core/learning_phase.hpp"
#include "core/safety_supervisor.hpp"
#include "hal/monotonic_clock.hpp"
#include "daemon/config_reload.hpp"
#include "daemon/control_protocol.hpp"
#include "daemon/signal_policy.hpp"

namespace cncfnn::daemon {

namespace {

cncfnn_lcm::model_t to_lcm_model(const core::FnnParams& p, const core::LearnerState& l, std::int64_t t_ns,
                                 const char* name) {
  cncfnn_lcm::model_t m{};
  m.t_ns = t_ns;
  m.controller = name;
  m.phase = static_cast<int8_t>(l.phase);
  m.learning_steps = static_cast<int64_t>(l.updates);
  m.n_inputs = static_cast<int32_t>(p.centre.rows());
  m.n_terms = static_cast<int32_t>(p.centre.cols());
  m.n_outputs = static_cast<int32_t>(p.we.rows());
  m.n_rules = static_cast<int32_t>(p.we.cols());
  m.input_gains.assign(p.wa.data(), p.wa.data() + p.wa.size());
  m.centres.resize(static_cast<std::size_t>(m.n_inputs));
  m.widths.resize(static_cast<std::size_t>(m.n_inputs));
  for (int i = 0; i < m.n_inputs; ++i) {
    for (int j = 0; j < m.n_terms; ++j) {
      m.centres[static_cast<std::size_t>(i)].push_back(p.centre(i, j));
      m.widths[static_cast<std::size_t>(i)].push_back(p.sigma(i, j));
    }
  }
  m.consequents.resize(static_cast<std::size_t>(m.n_outputs));
  for (int k = 0; k < m.n_outputs; ++k) {
    for (int r = 0; r < m.n_rules; ++r) m.consequents[static_cast<std::size_t>(k)].push_back(p.we(k, r));
  }
  m.output_gains.assign(p.wf.data(), p.wf.data() + p.wf.size());
  m.n_gains = 0;
  return m;
}

// A controller without a network publishes its gains.
cncfnn_lcm::model_t gains_model(const control::ControllerSettings& c, std::int64_t t_ns) {
  cncfnn_lcm::model_t m{};
  m.t_ns = t_ns;
  m.controller = control::to_string(c.kind);
  switch (c.kind) {
    case control::ControllerKind::kPi:
      m.gains = {c.pi.kp_pct_per_n, c.pi.ki_pct_per_n_s};
      break;
    case control::ControllerKind::kConstant:
      m.gains = {c.constant.override_pct};
      break;
    case control::ControllerKind::kMpc:  // its configured weights and machine model (the gain is identified)
      m.gains = {static_cast<double>(c.mpc.horizon_steps), static_cast<double>(c.mpc.control_moves),
                 c.mpc.move_weight, c.mpc.drive_lag_s, static_cast<double>(c.mpc.delay_steps),
                 c.mpc.prior_gain_n_per_pct};
      break;
    default:  // the network controllers publish their model, not gains
      break;
  }
  m.n_gains = static_cast<int32_t>(m.gains.size());
  return m;
}

std::string status_line(const TelemetryRecord& r, std::uint64_t drops, std::uint64_t events,
                        std::uint64_t lcm_failures) {
  return fmt::format("mode={} force={:.0f}N ref={:.0f}N override={}% applied={}% feed={:.0f}mm/min phase={} "
                     "E={:.3g} overruns={} drops={} events={} lcm_send_failures={}",
                     core::to_string(static_cast<core::SupervisorMode>(r.mode)), r.force_n, r.reference_n,
                     r.override_cmd_pct, r.override_applied_pct, r.feed_mm_per_min,
                     core::to_string(static_cast<core::LearningPhase>(r.phase)), r.cost, r.overruns, drops,
                     events, lcm_failures);
}

}  // namespace

ServiceLoop::ServiceLoop(const DaemonConfig& config, const ServiceWiring& wiring, std::int64_t now_ns)
    : config_(config),
      running_(config),
      w_(wiring),
      handled_(handled_signals()),
      controller_name_(control::to_string(config.cycle.controller.kind)),
      next_status_ns_(now_ns + hal::kNsPerS),
      next_model_ns_(now_ns),
      next_save_ns_(now_ns + static_cast<std::int64_t>(config.state.save_period_s * 1e9)),
      teach_(config.teach_in.fraction, config.teach_in.min_cut_s),
      tools_(wiring.tools),
      active_(config_tool()) {}

void ServiceLoop::take_signal(int sig) {
  switch (signal_action(sig)) {
    case SignalAction::kSafeStop:
      if (stop_requested_) {
        w_.log.info("{}: already stopping", signal_name(sig));
      } else {
        stop_requested_ = true;
        stop_signal_ = sig;
      }
      break;
    case SignalAction::kSaveNow:
      if (w_.mailbox != nullptr) {
        w_.log.info("{}: saving the model at the next snapshot, running on", signal_name(sig));
        save_now_ = true;
      } else {
        w_.log.info("{}: controller {} has no model to save, running on", signal_name(sig), controller_name_);
      }
      break;
    case SignalAction::kReload:
      (void)reload(signal_name(sig));
      break;
    case SignalAction::kIgnore:
      w_.log.warn("{} ignored: stopping the process would freeze the loop mid-cut", signal_name(sig));
      break;
    case SignalAction::kDefault:
      break;
  }
}

void ServiceLoop::drain_events() {
  EventRecord e;
  while (w_.events.try_pop(e)) {
    ++events_seen_;
    w_.lcm.publish(e);
    w_.log.warn("event {} (#{}) mode={} force={:.0f}N override={}%{}", core::supervisor_flag_name(e.flag), e.count,
                core::to_string(static_cast<core::SupervisorMode>(e.mode)), e.force_n, e.override_cmd_pct,
                e.feed_hold ? " feed hold" : "");
  }
}

void ServiceLoop::service_model(std::int64_t now) {
  if (w_.mailbox == nullptr) {
    if (now >= next_model_ns_) {
      w_.lcm.publish(gains_model(config_.cycle.controller, now));
      next_model_ns_ = now + static_cast<std::int64_t>(config_.telemetry.model_period_s * 1e9);
    }
    return;
  }
  const ModelSnapshot* s = w_.mailbox->try_read();
  if (s == nullptr) return;
  w_.lcm.publish(to_lcm_model(s->params, s->learner, s->t_ns, controller_name_));
  const std::filesystem::path file = w_.models->file_for(s->generation);  // the model's own tool's file
  if ((now >= next_save_ns_ || save_now_) && !file.empty()) {
    const core::FnnModel m{w_.models->shape(), s->params, s->we_initial, s->learner, {s->covariance}};
    try {
      config::save_model_atomic(file, m);
      ++model_saves_;
      w_.log.info("model saved to {}{}", file.string(), save_now_ ? " (on request)" : "");
    } catch (const std::exception& ex) {
      ++model_save_failures_;
      w_.log.error("{}", ex.what());
    }
    save_now_ = false;
    next_save_ns_ = now + static_cast<std::int64_t>(config_.state.save_period_s * 1e9);
  }
  w_.mailbox->release();
}

void ServiceLoop::log_status(std::int64_t now) {
  if (now < next_status_ns_ || records_ == 0) return;
  const std::string line = status_line(last_, w_.telemetry.dropped(), events_seen_, w_.lcm.failures());
  w_.log.info("{}", line);
  w_.notifier.status(line);
  next_status_ns_ = now + hal::kNsPerS;
}

void ServiceLoop::publish_health() {
  for (HealthRecord h; w_.health.try_pop(h);) {
    const ServiceCounters s{w_.telemetry.dropped(), w_.events.dropped(), w_.lcm.failures(), model_saves_,
                            model_save_failures_};
    w_.lcm.publish(to_lcm(h, s));
  }
}

std::string ServiceLoop::request(control::OperatorRequest r, const char* done) {
  if (w_.requests == nullptr || !w_.requests->try_push(r)) return "error the loop's request queue is full: try again";
  w_.log.info("control: {}", done);
  return std::string("ok ") + done;
}

std::string ServiceLoop::reload(const char* why) {
  ReloadPlan plan = plan_reload(running_, running_.source_file);
  ToolTable table;
  if (plan.accepted && !w_.tools_file.empty()) {
    try {
      table = ToolTable::load(w_.tools_file, tool_limits());
    } catch (const std::exception& e) {
      plan.accepted = false;
      plan.message = fmt::format("reload rejected, running on unchanged: {}", e.what());
    }
  }
  if (!plan.accepted) {
    w_.log.warn("{}: {}", why, plan.message);
    return "error " + plan.message;
  }
  const bool known_tool = active_tool_ > 0;
  if (plan.reference_n && !known_tool) {  // with a known tool its settings are sent again below
    if (w_.requests == nullptr || !w_.requests->try_push({control::OperatorRequestKind::kReference, *plan.reference_n})) {
      const std::string m = "reload rejected, running on unchanged: the loop's request queue is full, try again";
      w_.log.warn("{}: {}", why, m);
      return "error " + m;
    }
  }
  if (plan.reference_n) running_.cycle.controller.reference_n = *plan.reference_n;
  tools_ = std::move(table);
  w_.log.info("{}: {}", why, plan.message);
  // The tool in the spindle runs its (new) table entry over the (new) config;
  // should that have to wait, follow_tool() sends it with the next record.
  if (known_tool) {
    const std::int32_t tool = active_tool_;
    active_tool_ = -1;
    (void)select_tool(tool);
  }
  return "ok " + plan.message;
}

ResolvedTool ServiceLoop::config_tool() const {
  const control::ControlCycleConfig& c = running_.cycle;
  return {{c.controller.reference_n, c.supervisor.override_min_pct, c.supervisor.override_max_pct, c.conditioning.teeth},
          running_.state.model_file};
}

ToolLimits ServiceLoop::tool_limits() const {
  const control::ControlCycleConfig& c = running_.cycle;
  return {control::reference_range(c), c.supervisor.override_min_pct, c.supervisor.override_max_pct};
}

void ServiceLoop::follow_tool(std::int32_t cnc_tool) {
  const std::int32_t tool = operator_tool_ != 0 ? operator_tool_ : cnc_tool;
  if (tool == active_tool_) return;
  (void)select_tool(tool);
}

std::string ServiceLoop::select_tool(std::int32_t tool) {
  if (tool <= 0) {
    active_tool_ = tool;
    return "ok tool unknown: the settings stay";
  }
  if (w_.models != nullptr && w_.models->busy()) return "";  // the last change's model is still being swapped
  const std::optional<ToolEntry> e = tools_.find(tool);
  const ResolvedTool r = resolve_tool(e, config_tool());
  const control::ToolSettings& s = r.settings;
  if (w_.requests == nullptr || !w_.requests->try_push({control::OperatorRequestKind::kTool, 0.0, s})) return "";
  active_tool_ = tool;
  active_ = r;
  std::string m = fmt::format("tool {}{}: reference {} N, FMIN {} %, FMAX {} %, {} teeth", tool,
                              e ? "" : " is not in the tool table, the config's settings", s.reference_n,
                              s.override_min_pct, s.override_max_pct, s.teeth);
  if (w_.models != nullptr) {
    const std::string model = w_.models->offer(r.model);
    m += model.empty() ? fmt::format(", model {} (live)", r.model) : ", " + model;
  }
  if (e) m += " (tool table)";
  w_.log.info("{}", m);
  return "ok " + m;
}

std::string ServiceLoop::teach_in(ControlVerb verb) {
  if (verb == ControlVerb::kTeachInStart) {
    if (teach_.active()) return "error a teach-in is running (teach-in stop or cancel)";
    std::string reply = request({control::OperatorRequestKind::kDisable, 0.0},
                                "teach-in started: adaptive off, cut at the programmed feed, then teach-in stop");
    if (reply.rfind("ok", 0) == 0) teach_.start();
    return reply;
  }
  if (verb == ControlVerb::kTeachInCancel) {
    if (!teach_.active()) return "error no teach-in running";
    teach_.cancel();
    return request({control::OperatorRequestKind::kEnable, 0.0}, "teach-in cancelled: reference unchanged, adaptive on");
  }
  std::string why;
  const std::optional<TeachInResult> r = teach_.stop(why);
  if (!r) {
    w_.log.warn("teach-in: {}", why);
    if (why.rfind("no teach-in", 0) != 0) (void)request({control::OperatorRequestKind::kEnable, 0.0}, "adaptive on");
    return "error " + why;
  }
  const control::ReferenceRange range = w_.reference_range;
  if (!range.contains(r->reference_n)) {
    (void)request({control::OperatorRequestKind::kEnable, 0.0}, "adaptive on");
    const std::string m = fmt::format("teach-in: {} x peak {:.1f} N = {:.1f} N is outside ({}, {}) N: reference unchanged",
                                      config_.teach_in.fraction, r->peak_n, r->reference_n, range.above_n, range.below_n);
    w_.log.warn("{}", m);
    return "error " + m;
  }
  const std::string done = fmt::format("teach-in: peak {:.1f} N over {:.1f} s of cut, reference {:.1f} N ({} x peak), adaptive on",
                                       r->peak_n, r->seconds, r->reference_n, config_.teach_in.fraction);
  std::string reply = request({control::OperatorRequestKind::kReference, r->reference_n}, done.c_str());
  if (reply.rfind("ok", 0) != 0) return reply;
  (void)request({control::OperatorRequestKind::kEnable, 0.0}, "adaptive on");
  if (active_tool_ != 0 && !w_.tools_file.empty()) {  // stored for this tool
    tools_.set_reference(active_tool_, r->reference_n);
    try {
      tools_.save(w_.tools_file);
      reply += fmt::format("; stored for tool {} in {}", active_tool_, w_.tools_file.string());
      w_.log.info("teach-in: reference {:.1f} N stored for tool {} in {}", r->reference_n, active_tool_,
                  w_.tools_file.string());
    } catch (const std::exception& e) {
      reply += fmt::format("; NOT stored: {}", e.what());
      w_.log.error("teach-in: {}", e.what());
    }
  } else {
    reply += "; not stored (no tool number: cncfnnctl tool T)";
  }
  return reply;
}

std::string ServiceLoop::handle_control(std::string_view line) {
  const ControlCommand cmd = parse_control_line(line);
  switch (cmd.verb) {
    case ControlVerb::kStatus:
      return "ok " + status_json(last_, ControlStatusExtra{controller_name_, records_, active_tool_,
                                                           active_.settings.override_min_pct,
                                                           active_.settings.override_max_pct, active_.settings.teeth,
                                                           w_.models ? w_.models->live_file().filename().string() : ""});
    case ControlVerb::kEnable:
      if (teach_.active()) {
        teach_.cancel();
        w_.log.info("control: enable cancels the teach-in");
      }
      return request({control::OperatorRequestKind::kEnable, 0.0}, "adaptive on");
    case ControlVerb::kDisable:
      return request({control::OperatorRequestKind::kDisable, 0.0}, "adaptive off: override ramps to 100 %");
    case ControlVerb::kReference: {
      const control::ReferenceRange& range = w_.reference_range;
      if (!range.contains(cmd.value)) {
        return fmt::format("error reference = {}: must be in ({}, {}) N (supervisor.cut_on_force_n, "
                           "supervisor.overload_force_n)", cmd.value, range.above_n, range.below_n);
      }
      const std::string done = fmt::format("reference {} N", cmd.value);
      return request({control::OperatorRequestKind::kReference, cmd.value}, done.c_str());  // until the next tool change
    }
    case ControlVerb::kTool:
      operator_tool_ = static_cast<std::int32_t>(cmd.value);
      if (operator_tool_ == 0) {
        const std::int32_t cnc_tool = last_.tool_number;
        active_tool_ = -1;  // re-select whatever the CNC says
        const std::string r = select_tool(cnc_tool);
        return r.empty() ? "ok following the CNC's tool number (its settings follow)"
                         : r + " (following the CNC's tool number)";
      }
      {
        const std::string r = select_tool(operator_tool_);
        return r.empty() ? fmt::format("ok tool {} (its settings follow within milliseconds: a model change was in flight)",
                                       operator_tool_)
                         : r;
      }
    case ControlVerb::kSave:
      if (w_.mailbox == nullptr) return fmt::format("error controller {} has no model to save", controller_name_);
      save_now_ = true;
      w_.log.info("control: save requested");
      return "ok save requested (at the next model snapshot)";
    case ControlVerb::kReload:
      return reload("control: reload");
    case ControlVerb::kTeachInStart:
    case ControlVerb::kTeachInStop:
    case ControlVerb::kTeachInCancel:
      return teach_in(cmd.verb);
    case ControlVerb::kHelp:
      return "ok status enable disable reference N tool T save reload teach-in start|stop|cancel help";
    case ControlVerb::kInvalid:
      break;
  }
  return "error " + cmd.error;
}

void ServiceLoop::tick() {
  constexpr timespec kTick{0, 1'000'000};
  siginfo_t info{};
  const int sig = sigtimedwait(&handled_, &info, &kTick);
  if (sig > 0) take_signal(sig);
  const std::int64_t now = hal::monotonic_ns();
  TelemetryRecord r;
  while (w_.telemetry.try_pop(r)) {
    w_.lcm.publish(r, w_.telemetry.dropped());
    last_ = r;
    ++records_;
    for (const std::string& line : limitations_.update(r)) w_.log.info("{}", line);
    teach_.update(r);
    follow_tool(r.tool_number);
  }
  drain_events();
  publish_health();
  service_model(now);
  if (w_.models != nullptr) {
    const std::string m = w_.models->poll();
    if (!m.empty()) w_.log.info("{}", m);
  }
  if (w_.backend_service) w_.backend_service();
  if (w_.control != nullptr) w_.control->poll(now, [this](std::string_view line) { return handle_control(line); });
  (void)w_.notifier.watchdog(w_.loop.cycles(), now);
  log_status(now);
}

void ServiceLoop::drain_after_stop() {
  // The cycles after the last drain, then the partial trace batch: the log
  // ends with the safe state, not 10 ms before it.
  for (TelemetryRecord r; w_.telemetry.try_pop(r);) w_.lcm.publish(r, w_.telemetry.dropped());
  drain_events();
  w_.lcm.flush_trace();
}

}  // namespace cncfnn::daemon
