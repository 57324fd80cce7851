#include "core/combined_learning_config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cncfnn::core {

namespace {

void check(std::vector<std::string>& out, const char* name, double v, double lo, double hi,
           bool lo_open, bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream s;
    s << name << " = " << v << ": must be in " << (lo_open ? "(" : "[") << lo << ", " << hi
      << (hi_open ? ")" : "]");
    out.push_back(s.str());
  }
}

constexpr double kBig = 1e12;

}  // namespace

std::vector<std::string> CombinedLearningConfig::problems() const {
  std::vector<std::string> p;
  check(p, "eta_wa", eta_wa, 0, kBig, false, false);
  check(p, "eta_centre", eta_centre, 0, kBig, false, false);
  check(p, "eta_sigma", eta_sigma, 0, kBig, false, false);
  check(p, "eta_wf", eta_wf, 0, kBig, false, false);
  check(p, "eta_w23", eta_w23, 0, kBig, false, false);
  check(p, "weight_wa", weight_wa, 0, kBig, false, false);
  check(p, "weight_centre", weight_centre, 0, kBig, false, false);
  check(p, "weight_sigma", weight_sigma, 0, kBig, false, false);
  check(p, "weight_wf", weight_wf, 0, kBig, false, false);
  check(p, "weight_w23", weight_w23, 0, kBig, false, false);
  check(p, "max_step_fraction", max_step_fraction, 0, 2, true, true);
  check(p, "step_fraction", step_fraction, 0, max_step_fraction, true, false);
  check(p, "eps_ebp", eps_ebp, 0, kBig, true, false);
  check(p, "eps_sn", eps_sn, 0, eps_ebp, true, true);
  check(p, "back_to_ebp_factor", back_to_ebp_factor, 1, kBig, false, false);
  check(p, "resume_sn_factor", resume_sn_factor, 1, kBig, false, false);
  check(p, "cost_filter", cost_filter, 0, 1, true, false);
  check(p, "forgetting", forgetting, 0.5, 1, false, false);
  check(p, "initial_covariance", initial_covariance, 0, kBig, true, false);
  check(p, "max_covariance_trace", max_covariance_trace, 0, 1e300, true, false);
  check(p, "min_sigma", min_sigma, 0, 6, true, false);
  check(p, "min_centre_gap", min_centre_gap, 0, 2, false, false);
  check(p, "gain_ratio_min", gain_ratio_min, 0, 1, true, false);
  check(p, "gain_ratio_max", gain_ratio_max, 1, kBig, false, false);
  check(p, "consequent_limit", consequent_limit, 0, kBig, true, false);
  check(p, "consequent_trust_region", consequent_trust_region, 0, kBig, false, false);
  check(p, "centre_trust_region", centre_trust_region, 0, kBig, false, false);
  check(p, "width_ratio_min", width_ratio_min, 0, 1, false, false);
  check(p, "width_ratio_max", width_ratio_max, 1, kBig, false, false);
  return p;
}

void CombinedLearningConfig::validate() const {
  const auto p = problems();
  if (p.empty()) return;
  std::string msg = "CombinedLearningConfig:";
  for (const auto& s : p) msg += "\n  " + s;
  throw std::invalid_argument(msg);
}

}  // namespace cncfnn::core
