#pragma once
// Settings of the combined learning (CL) algorithm. Plain data; validated by
// validate(), which names the field, the value and the allowed range.

#include <string>
#include <vector>

namespace cncfnn::core {

/// What EBP minimises. E = sum_k e_k^2 / 2 in both cases.
enum class CostKind {
  kQuadratic,  ///< J = E (gradient linear in e)
  kQuartic,    ///< J = E^2 / 2, the paper's eq. (10) (gradient ~ e^3 near zero)
};

/// How EBP picks its learning rates.
enum class RateMode {
  kFixed,    ///< eta per parameter group as configured (then capped by the joint bound)
  kOptimal,  ///< one-step optimum: sum_p eta_p (dE/dw_p)^2 = step_fraction (NOTES.md item 5)
};

struct CombinedLearningConfig {
  CostKind cost = CostKind::kQuadratic;
  RateMode rate_mode = RateMode::kOptimal;

  // kFixed: learning rate of each parameter group.
  double eta_wa = 1e-4;
  double eta_centre = 1e-2;
  double eta_sigma = 1e-2;
  double eta_wf = 1e-3;
  /// FNN5 component weights w23 (MembershipKind::kFnn5 only; 0 freezes them).
  double eta_w23 = 1e-2;
  // kOptimal: relative share of each group in the normalised step.
  double weight_wa = 1.0;
  double weight_centre = 1.0;
  double weight_sigma = 1.0;
  double weight_wf = 1.0;
  double weight_w23 = 1.0;  ///< FNN5 only
  /// kOptimal: target of B = sum_p eta_p s_p (1 = the one-step optimum).
  double step_fraction = 1.0;
  /// Hard cap on B enforced on every EBP update in both modes; must be < 2.
  double max_step_fraction = 1.5;

  // Phase switching on the filtered cost E_f (NOTES.md item 7 for the values).
  double eps_ebp = 0.01;             ///< EBP -> SN when E_f <= eps_ebp
  double eps_sn = 1e-4;              ///< SN -> converged when E_f <= eps_sn
  double back_to_ebp_factor = 4.0;   ///< SN/converged -> EBP when E_f > factor * eps_ebp
  double resume_sn_factor = 10.0;    ///< converged -> SN when E_f > factor * eps_sn
  double cost_filter = 0.5;          ///< E_f += cost_filter (E - E_f); 1 = unfiltered

  // SN (recursive least squares on the consequents).
  double forgetting = 0.995;         ///< lambda in (0, 1]
  double initial_covariance = 10.0;  ///< Q_0 = q0 I (universe units^2 per output unit^2)
  double max_covariance_trace = 1e5; ///< wind-up guard

  // Parameter guards.
  double min_sigma = 0.25;           ///< smallest membership width (universe units)
  double min_centre_gap = 0.25;      ///< smallest distance between neighbouring centres
  double gain_ratio_min = 0.1;       ///< wa, wf stay within [min, max] x their nominal value
  double gain_ratio_max = 10.0;
  double consequent_limit = 6.0;     ///< |We| <= limit (the universe)
  // Trust regions around the reference parameters (defaults: off).
  double consequent_trust_region = 1e9;  ///< |We - We_ref| <= this
  double centre_trust_region = 1e9;      ///< |C - C_ref| <= this
  double width_ratio_min = 0.0;          ///< sigma >= ratio x sigma_ref
  double width_ratio_max = 1e9;          ///< sigma <= ratio x sigma_ref

  /// Every problem as "field = value: must be ..."; empty when valid.
  [[nodiscard]] std::vector<std::string> problems() const;
  /// Throws std::invalid_argument listing problems().
  void validate() const;
};

}  // namespace cncfnn::core
