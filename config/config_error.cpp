#include "config/config_error.hpp"

#include <algorithm>

namespace cncfnn::config {

std::string ConfigProblem::to_string() const {
  if (line <= 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
}

namespace {

std::vector<ConfigProblem> sorted(std::vector<ConfigProblem> problems) {
  std::stable_sort(problems.begin(), problems.end(), [](const ConfigProblem& a, const ConfigProblem& b) {
    if (a.file != b.file) return a.file < b.file;
    if (a.line != b.line) return a.line < b.line;
    return a.column < b.column;
  });
  return problems;
}

std::string compose(const std::vector<ConfigProblem>& problems) {
  std::string file = problems.empty() ? std::string("<config>") : problems.front().file;
  std::string text = std::to_string(problems.size()) + (problems.size() == 1 ? " problem" : " problems") +
                     " in " + file + ":";
  for (const ConfigProblem& p : problems) text += "\n  " + p.to_string();
  return text;
}

}  // namespace

ConfigError::ConfigError(std::vector<ConfigProblem> problems)
    : std::runtime_error(compose(sorted(problems))), problems_(sorted(std::move(problems))) {}

}  // namespace cncfnn::config
