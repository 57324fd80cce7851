#include "core/learning_phase.hpp"

namespace cncfnn::core {

std::string_view to_string(LearningPhase phase) noexcept {
  switch (phase) {
    case LearningPhase::kFrozen: return "frozen";
    case LearningPhase::kEbp: return "ebp";
    case LearningPhase::kSn: return "sn";
    case LearningPhase::kConverged: return "converged";
  }
  return "unknown";
}

}  // namespace cncfnn::core
