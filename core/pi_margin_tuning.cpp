#include "core/pi_margin_tuning.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace cncfnn::core {

std::vector<std::string> PiMarginSpec::problems() const {
  std::vector<std::string> p;
  if (!(gain_margin > 1.0 && gain_margin <= 20.0)) {
    std::ostringstream s;
    s << "gain_margin = " << gain_margin << ": must be in (1, 20]";
    p.push_back(s.str());
  }
  if (!(phase_margin_deg > 0.0 && phase_margin_deg < 90.0)) {
    std::ostringstream s;
    s << "phase_margin_deg = " << phase_margin_deg << ": must be in (0, 90)";
    p.push_back(s.str());
  }
  return p;
}

PiMarginTuning tune_pi_from_margins(const FopdtModel& model, const PiMarginSpec& spec,
                                    double controller_period_s, const PiFeedControllerConfig& base) {
  const auto problems = spec.problems();
  if (!problems.empty()) {
    std::string msg = "PI from margins:";
    for (const auto& s : problems) msg += " " + s + ";";
    throw std::invalid_argument(msg);
  }
  std::ostringstream what;
  what << "K = " << model.gain << ", T = " << model.time_constant_s << " s, L = " << model.dead_time_s << " s";
  if (!(model.gain > 0.0) || !(model.time_constant_s > 0.0) || !(model.dead_time_s >= 0.0) ||
      !std::isfinite(model.gain) || !std::isfinite(model.time_constant_s) || !std::isfinite(model.dead_time_s)) {
    throw std::invalid_argument("PI from margins: model " + what.str() +
                                ": must have K > 0, T > 0, L >= 0, all finite");
  }
  if (!(controller_period_s > 0.0) || !std::isfinite(controller_period_s)) {
    throw std::invalid_argument("PI from margins: controller period must be > 0");
  }
  PiMarginTuning t;
  t.model = model;
  t.design_plant =
      DeadTimePlant::first_order(model.gain, model.time_constant_s, model.dead_time_s + 0.5 * controller_period_s);
  // Ti from a hundredth to a hundred times the plant's time scale.
  const double scale = model.time_constant_s + model.dead_time_s + controller_period_s;
  const double phi = spec.phase_margin_deg * std::numbers::pi / 180.0;
  const PiFromMargins sol = pi_from_margins(t.design_plant, spec.gain_margin, phi, 0.01 * scale, 100.0 * scale);
  if (sol.preferred < 0) {
    std::ostringstream s;
    s << "PI from margins: no stable PI controller gives Am = " << spec.gain_margin
      << ", phi_m = " << spec.phase_margin_deg << " deg for " << what.str() << " (" << sol.count
      << " unstable solutions)";
    throw std::invalid_argument(s.str());
  }
  t.gains = sol.solutions[static_cast<std::size_t>(sol.preferred)];
  t.margins = compute_margins(t.design_plant, t.gains);
  t.config = base;
  t.config.kp_pct_per_n = t.gains.kc;
  t.config.ki_pct_per_n_s = t.gains.kc / t.gains.ti_s;
  t.config.tuned_from_margins = true;
  return t;
}

}  // namespace cncfnn::core
