#pragma once
// The one exception every configuration loader throws: all problems of one
// file at once, each already formatted as "FILE:LINE:COL: what".

#include <stdexcept>
#include <string>
#include <vector>

namespace cncfnn::config {

/// One problem found in a configuration file. line/column are 1-based
/// (0 when the problem has no position, e.g. the file cannot be opened).
struct ConfigProblem {
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;  ///< e.g. "cut.spindle_rpm = -5: must be in [1, 40000]"

  /// "FILE:LINE:COL: message" (or "FILE: message" without a position).
  [[nodiscard]] std::string to_string() const;
};

/// Thrown at load time with every problem of the file, ordered by position.
/// what() is "N problem(s) in FILE:\n" followed by one problem per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigProblem> problems);
  [[nodiscard]] const std::vector<ConfigProblem>& problems() const noexcept { return problems_; }

 private:
  std::vector<ConfigProblem> problems_;
};

}  // namespace cncfnn::config
