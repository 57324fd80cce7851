#pragma once
// The local control protocol (docs/control.md): one request line in, one
// reply line out, over the daemon's Unix-domain socket. Pure text handling,
// so that the parser is tested without a socket.
//
//   status               -> ok {"mode":"control","adaptive":true,...}
//   enable | disable     -> ok adaptive on | ok adaptive off
//   reference N          -> ok reference N | error ...
//   tool T               -> ok tool T: ... (0: follow the CNC's tool number again)
//   save                 -> ok save requested
//   reload               -> ok reload of FILE: ... | error reload rejected, running on unchanged: ...
//   teach-in start|stop|cancel -> ok teach-in ... | error ...
//   help                 -> ok status enable disable reference N save reload teach-in start|stop|cancel help
// Anything else, or a bad value, -> error <what and why>.

#include <cstdint>
#include <string>
#include <string_view>

#include "daemon/telemetry_record.hpp"

namespace cncfnn::daemon {

enum class ControlVerb : std::uint8_t {
  kStatus, kEnable, kDisable, kReference, kTool, kSave, kReload, kTeachInStart, kTeachInStop, kTeachInCancel, kHelp,
  kInvalid
};

struct ControlCommand {
  ControlVerb verb = ControlVerb::kInvalid;
  double value = 0.0;    ///< kReference: newtons; kTool: the tool number (0: the CNC's)
  std::string error;     ///< kInvalid: why
};

/// Longest request line accepted (a longer one is an error, not buffered on).
inline constexpr std::size_t kMaxControlLine = 256;

[[nodiscard]] ControlCommand parse_control_line(std::string_view line);

/// What `status` reports besides the last cycle's record.
struct ControlStatusExtra {
  const char* controller = "";
  std::uint64_t records = 0;  ///< cycles seen by the service thread (0: none yet)
  std::int32_t tool = 0;      ///< the active tool (0: unknown)
  // What the active tool runs with (its tool-table entry over the config).
  double override_min_pct = 0.0;  ///< FMIN
  double override_max_pct = 0.0;  ///< FMAX
  int teeth = 0;
  std::string model{};  ///< file name of the live model ("" without one)
};

/// The reply payload of `status`: one JSON object on one line.
[[nodiscard]] std::string status_json(const TelemetryRecord& r, const ControlStatusExtra& extra);

}  // namespace cncfnn::daemon
