#pragma once
// What an operator may change in a running cycle (daemon/control_server.hpp
// takes it from the local control socket, never from LCM): adaptive control on
// or off, and the force reference. A plain value that crosses from the service
// thread to the real-time thread by copy.

#include <cstdint>
#include <type_traits>

#include "control/control_cycle_config.hpp"

namespace cncfnn::control {

enum class OperatorRequestKind : std::uint8_t {
  kEnable = 0,     ///< adaptive control on (the controller starts from the override in force)
  kDisable = 1,    ///< adaptive control off: the request ramps to 100 %, learning frozen, no feed hold
  kReference = 2,  ///< new force reference [N] in `value`
  kTool = 3,       ///< a tool change: every setting of `tool` at once
};

/// What a tool brings to the cycle (daemon/tool_table.hpp: its table entry,
/// each value the config's where the entry has none). Applied all at once or
/// not at all.
struct ToolSettings {
  double reference_n = 0.0;
  double override_min_pct = 0.0;  ///< FMIN: within the config's FMIN..FMAX
  double override_max_pct = 0.0;  ///< FMAX
  int teeth = 0;                  ///< the tooth period with the config's spindle speed
};

struct OperatorRequest {
  OperatorRequestKind kind = OperatorRequestKind::kEnable;
  double value = 0.0;
  ToolSettings tool{};  ///< kTool only
};
static_assert(std::is_trivially_copyable_v<OperatorRequest>);

/// Most teeth a tool may have (conditioning.teeth's range).
inline constexpr int kMaxToolTeeth = 64;

/// A reference the running cycle accepts lies strictly between the cut
/// detection's on-threshold (below it the cut would not be seen as one) and
/// the overload threshold (at it every cut would end in an overload).
struct ReferenceRange {
  double above_n = 0.0;
  double below_n = 0.0;
  [[nodiscard]] bool contains(double n) const noexcept { return n > above_n && n < below_n; }
};
[[nodiscard]] inline ReferenceRange reference_range(const ControlCycleConfig& c) noexcept {
  return {c.supervisor.cut_on_force_n, c.supervisor.overload_force_n};
}

}  // namespace cncfnn::control
