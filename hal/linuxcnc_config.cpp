#include "hal/linuxcnc_config.hpp"

#include <stdexcept>

namespace cncfnn::hal {

std::vector<std::string> validate(const LinuxCncConfig& c, const std::string& prefix) {
  std::vector<std::string> problems;
  const std::string key = prefix + ".component = '" + c.component + "': ";
  if (c.component.empty() || c.component.size() > kMaxLinuxCncComponentName) {
    problems.push_back(key + "must be 1.." + std::to_string(kMaxLinuxCncComponentName) +
                       " characters (HAL names are at most 47 with the pin suffix)");
  } else if (c.component.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
             std::string::npos) {
    problems.push_back(key + "must contain only letters, digits, '_' and '-' (a HAL component name)");
  }
  if (c.force_seq_timeout_us < 0 || c.force_seq_timeout_us > kMaxLinuxCncForceSeqTimeoutUs) {
    problems.push_back(prefix + ".force_seq_timeout_us = " + std::to_string(c.force_seq_timeout_us) + ": must be 0.." +
                       std::to_string(kMaxLinuxCncForceSeqTimeoutUs) + " us (0: force-seq not watched)");
  }
  return problems;
}

void validate_or_throw(const LinuxCncConfig& c, const std::string& prefix) {
  const auto problems = validate(c, prefix);
  if (problems.empty()) return;
  std::string msg = "invalid LinuxCNC configuration:";
  for (const auto& s : problems) msg += "\n  " + s;
  throw std::invalid_argument(msg);
}

}  // namespace cncfnn::hal
