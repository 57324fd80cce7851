// The control socket's text protocol (docs/control.md), without a socket.
#include "daemon/control_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/safety_supervisor.hpp"

namespace cncfnn::daemon {
namespace {

TEST(ControlProtocol, ParsesEveryVerbAndTheReferenceValue) {
  EXPECT_EQ(parse_control_line("status").verb, ControlVerb::kStatus);
  EXPECT_EQ(parse_control_line("  enable \r\n").verb, ControlVerb::kEnable);
  EXPECT_EQ(parse_control_line("disable").verb, ControlVerb::kDisable);
  EXPECT_EQ(parse_control_line("save").verb, ControlVerb::kSave);
  EXPECT_EQ(parse_control_line("help").verb, ControlVerb::kHelp);
  EXPECT_EQ(parse_control_line("reload").verb, ControlVerb::kReload);
  EXPECT_EQ(parse_control_line("teach-in start").verb, ControlVerb::kTeachInStart);
  EXPECT_EQ(parse_control_line("teach-in  stop").verb, ControlVerb::kTeachInStop);
  EXPECT_EQ(parse_control_line("teach-in cancel").verb, ControlVerb::kTeachInCancel);
  const ControlCommand r = parse_control_line("reference 712.5");
  EXPECT_EQ(r.verb, ControlVerb::kReference);
  EXPECT_EQ(r.value, 712.5);
}

TEST(ControlProtocol, BadRequestsAreInvalidWithAMessageNamingWhatIsWrong) {
  const struct {
    const char* line;
    const char* says;
  } cases[] = {
      {"", "empty request"},
      {"stop", "unknown command 'stop'"},
      {"reference", "needs a force in N"},
      {"reference 7OO", "reference = 7OO: must be a finite number"},
      {"reference 700 N", "reference = 700 N: must be a finite number"},
      {"reference nan", "must be a finite number"},
      {"reference inf", "must be a finite number"},
      {"status now", "status: takes no argument"},
      {"teach-in", "teach-in: needs start, stop or cancel"},
      {"teach-in go", "teach-in go: must be start, stop or cancel"},
  };
  for (const auto& c : cases) {
    const ControlCommand cmd = parse_control_line(c.line);
    EXPECT_EQ(cmd.verb, ControlVerb::kInvalid) << c.line;
    EXPECT_NE(cmd.error.find(c.says), std::string::npos) << c.line << " -> " << cmd.error;
  }
  EXPECT_EQ(parse_control_line(std::string(kMaxControlLine + 1, 'a')).verb, ControlVerb::kInvalid);
}

TEST(ControlProtocol, StatusIsOneJsonLineWithTheLimitationsByName) {
  TelemetryRecord r;
  r.mode = static_cast<std::uint8_t>(core::SupervisorMode::kControl);
  r.supervisor_flags = core::kSupFlagClampedMax | core::kSupFlagSlewLimited;
  r.force_n = 612.34;
  r.reference_n = 750.0;
  r.override_cmd_pct = 150;
  r.adaptive = false;
  const std::string s = status_json(r, {"fnn", 42, 7, 60.0, 120.0, 3, "model-t7.txt"});
  EXPECT_EQ(s.find('\n'), std::string::npos);
  EXPECT_EQ(s.front(), '{');
  EXPECT_EQ(s.back(), '}');
  EXPECT_NE(s.find("\"mode\":\"control\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"adaptive\":false"), std::string::npos) << s;
  EXPECT_NE(s.find(std::string("\"reasons\":[\"") + core::supervisor_flag_name(core::kSupFlagClampedMax)),
            std::string::npos) << s;
  EXPECT_NE(s.find(core::supervisor_flag_name(core::kSupFlagSlewLimited)), std::string::npos) << s;
  EXPECT_NE(s.find("\"force_n\":612.3"), std::string::npos) << s;
  EXPECT_NE(s.find("\"controller\":\"fnn\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"tool\":7"), std::string::npos) << s;
  EXPECT_NE(s.find("\"fmin_pct\":60,\"fmax_pct\":120,\"teeth\":3,\"model\":\"model-t7.txt\"}"), std::string::npos) << s;
  r.force_n = std::nan("");  // JSON has no NaN: a dead sensor reads 0 here, the reasons say why
  EXPECT_NE(status_json(r, {"fnn", 1}).find("\"force_n\":0.0"), std::string::npos);
}

}  // namespace
}  // namespace cncfnn::daemon
