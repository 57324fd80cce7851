#pragma once
// Checks yaml-cpp 0.7 does not make itself: duplicate keys in a mapping
// (it keeps one silently), an unterminated quoted scalar (accepted silently
// at end of file), more than one document. Syntax errors are turned into
// positioned problems too.

#include <string>
#include <vector>

#include "config/config_error.hpp"

namespace cncfnn::config {

/// All structural problems of `text`; empty if the document is sound.
[[nodiscard]] std::vector<ConfigProblem> lint_yaml(const std::string& text, const std::string& file);

}  // namespace cncfnn::config
