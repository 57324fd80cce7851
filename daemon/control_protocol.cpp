#include "daemon/control_protocol.hpp"

#include <spdlog/fmt/fmt.h>

#include <charconv>
#include <cmath>

#include "core/learning_phase.hpp"
#include "core/safety_supervisor.hpp"

namespace cncfnn::daemon {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

ControlCommand invalid(std::string why) {
  ControlCommand c;
  c.error = std::move(why);
  return c;
}

}  // namespace

ControlCommand parse_control_line(std::string_view line) {
  if (line.size() > kMaxControlLine) return invalid(fmt::format("request longer than {} bytes", kMaxControlLine));
  line = trim(line);
  const auto space = line.find_first_of(" \t");
  const std::string_view verb = line.substr(0, space);
  const std::string_view arg = space == std::string_view::npos ? std::string_view{} : trim(line.substr(space));
  auto no_arg = [&](ControlVerb v) {
    if (!arg.empty()) return invalid(fmt::format("{}: takes no argument (got '{}')", verb, arg));
    ControlCommand c;
    c.verb = v;
    return c;
  };
  if (verb == "status") return no_arg(ControlVerb::kStatus);
  if (verb == "enable") return no_arg(ControlVerb::kEnable);
  if (verb == "disable") return no_arg(ControlVerb::kDisable);
  if (verb == "save") return no_arg(ControlVerb::kSave);
  if (verb == "reload") return no_arg(ControlVerb::kReload);
  if (verb == "tool") {
    int t = -1;
    const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), t);
    if (arg.empty() || ec != std::errc{} || end != arg.data() + arg.size() || t < 0 || t > 99'999'999) {
      return invalid(fmt::format("tool = {}: must be a tool number in [0, 99999999] (0: the CNC's)", arg));
    }
    ControlCommand c;
    c.verb = ControlVerb::kTool;
    c.value = t;
    return c;
  }
  if (verb == "teach-in") {
    ControlCommand c;
    if (arg == "start") c.verb = ControlVerb::kTeachInStart;
    if (arg == "stop") c.verb = ControlVerb::kTeachInStop;
    if (arg == "cancel") c.verb = ControlVerb::kTeachInCancel;
    if (arg.empty()) return invalid("teach-in: needs start, stop or cancel");
    if (c.verb == ControlVerb::kInvalid) return invalid(fmt::format("teach-in {}: must be start, stop or cancel", arg));
    return c;
  }
  if (verb == "help") return no_arg(ControlVerb::kHelp);
  if (verb == "reference") {
    if (arg.empty()) return invalid("reference: needs a force in N (reference 700)");
    double v = 0.0;
    const auto [end, ec] = std::from_chars(arg.data(), arg.data() + arg.size(), v);
    if (ec != std::errc{} || end != arg.data() + arg.size() || !std::isfinite(v)) {
      return invalid(fmt::format("reference = {}: must be a finite number of newtons", arg));
    }
    ControlCommand c;
    c.verb = ControlVerb::kReference;
    c.value = v;
    return c;
  }
  if (verb.empty()) return invalid("empty request (try: help)");
  return invalid(fmt::format("unknown command '{}' (known: status enable disable reference tool save reload teach-in help)", verb));
}

std::string status_json(const TelemetryRecord& r, const ControlStatusExtra& extra) {
  // The limitations in force, by name (the supervisor's flags of the last cycle).
  std::string reasons;
  for (std::uint32_t bits = r.supervisor_flags; bits != 0; bits &= bits - 1) {
    const char* name = core::supervisor_flag_name(bits & (~bits + 1));
    if (*name == '\0') continue;
    reasons += fmt::format("{}\"{}\"", reasons.empty() ? "" : ",", name);
  }
  return fmt::format(
      "{{\"controller\":\"{}\",\"cycles_seen\":{},\"cycle\":{},\"tool\":{},\"mode\":\"{}\",\"adaptive\":{},\"reasons\":[{}],"
      "\"force_n\":{:.1f},\"reference_n\":{:.1f},\"override_cmd_pct\":{},\"override_applied_pct\":{},"
      "\"feed_hold\":{},\"cycle_running\":{},\"learning\":{},\"phase\":\"{}\",\"fmin_pct\":{},\"fmax_pct\":{},"
      "\"teeth\":{},\"model\":\"{}\"}}",
      extra.controller, extra.records, r.cycle, extra.tool, core::to_string(static_cast<core::SupervisorMode>(r.mode)),
      r.adaptive, reasons, std::isfinite(r.force_n) ? r.force_n : 0.0, r.reference_n, r.override_cmd_pct,
      r.override_applied_pct, r.feed_hold, r.cycle_running, r.learning,
      core::to_string(static_cast<core::LearningPhase>(r.phase)), extra.override_min_pct, extra.override_max_pct,
      extra.teeth, extra.model);
}

}  // namespace cncfnn::daemon
