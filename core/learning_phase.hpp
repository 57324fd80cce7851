#pragma once
#include <string_view>

#include "core/feed_controller.hpp"

namespace cncfnn::core {

/// Stable lower-case name of a phase, for CSV traces, logs and telemetry.
[[nodiscard]] std::string_view to_string(LearningPhase phase) noexcept;

}  // namespace cncfnn::core
