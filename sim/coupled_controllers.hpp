#pragma once
// The two-input, two-output controllers of the coupled experiment: feed and
// spindle-speed overrides from the cutting force and the spindle power.
//   TwoLoopPiController      two independent core::PiFeedController loops,
//                            paired feed -> force / spindle -> power
//                            ("diagonal") or feed -> power / spindle -> force
//                            ("crossed");
//   RobustCoupledController  the m = 2 robust neuro-fuzzy controller (Lin,
//                            Tsai, Liu) with its decoupling, on y = (F / F0,
//                            P / P0), relative degree 1, acting on override
//                            rates which it integrates into the overrides.
// step() is real-time safe: no allocation, no throw.

#include <Eigen/Dense>
#include <cstdint>
#include <string_view>

#include "core/pi_feed_controller.hpp"
#include "core/robust_neuro_fuzzy_controller.hpp"
#include "sim/coupled_scenario.hpp"
#include "sim/cut_static_response.hpp"

namespace cncfnn::sim {

/// One step's input: measurements, the prefiltered references with their rates, what the CNC applied.
struct CoupledInput {
  double force_n = 0.0;
  double power_w = 0.0;
  double force_ref_n = 0.0;
  double force_ref_rate_n_per_s = 0.0;
  double power_ref_w = 0.0;
  double power_ref_rate_w_per_s = 0.0;
  double applied_feed_pct = 100.0;
  double applied_spindle_pct = 100.0;
  double dt_s = 0.0;
};

struct CoupledOutput {
  double feed_pct = 100.0;
  double spindle_pct = 100.0;
  std::uint32_t flags = 0;  ///< ControllerFlag / RobustNfcFlag bits
};

class CoupledController {
 public:
  virtual ~CoupledController() = default;
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
  /// Bumpless start from the applied overrides (cut entry).
  virtual void reset(double feed_pct, double spindle_pct) noexcept = 0;
  [[nodiscard]] virtual CoupledOutput step(const CoupledInput& in) noexcept = 0;
};

enum class LoopPairing : std::uint8_t {
  kDiagonal = 0,  ///< feed -> force, spindle -> power
  kCrossed = 1,   ///< feed -> power, spindle -> force
};

class TwoLoopPiController final : public CoupledController {
 public:
  TwoLoopPiController(LoopPairing pairing, const PiPairSettings& gains, const CoupledLoopSettings& loop);
  [[nodiscard]] std::string_view name() const noexcept override {
    return pairing_ == LoopPairing::kDiagonal ? "pi-diagonal" : "pi-crossed";
  }
  void reset(double feed_pct, double spindle_pct) noexcept override;
  [[nodiscard]] CoupledOutput step(const CoupledInput& in) noexcept override;

 private:
  LoopPairing pairing_;
  core::PiFeedController feed_;
  core::PiFeedController spindle_;
};

/// Nominal gains for the robust controller's start: d(F, P) / d(overrides) identified
/// on the scenario's first segment at 100 % / 100 % (what a short test cut gives).
[[nodiscard]] CutJacobian nominal_jacobian(const CoupledScenario& scenario);

class RobustCoupledController final : public CoupledController {
 public:
  /// law: both of the paper's adaptation laws. jacobian: nominal gains, the start of G^.
  /// adaptive = false never adapts: G^ stays J0, f^ = 0, a_LR = 0, i.e. a static
  /// decoupler J0^-1 after two integral controllers of gain alpha with reference-rate
  /// feedforward (the baseline that shows what the adaptation adds).
  /// Throws std::invalid_argument / std::runtime_error from the core controller.
  RobustCoupledController(core::RobustAdaptationLaw law, const CoupledScenario& scenario,
                          const CutJacobian& jacobian, bool adaptive = true);
  [[nodiscard]] std::string_view name() const noexcept override {
    if (!adaptive_) return "rnfc-fixed";
    return law_ == core::RobustAdaptationLaw::kGradient ? "rnfc-gradient" : "rnfc-robust";
  }
  void reset(double feed_pct, double spindle_pct) noexcept override;
  [[nodiscard]] CoupledOutput step(const CoupledInput& in) noexcept override;

  [[nodiscard]] const core::RobustNeuroFuzzyController& core() const noexcept { return rnfc_; }

 private:
  core::RobustAdaptationLaw law_;
  bool adaptive_;
  double force_scale_n_;
  double power_scale_w_;
  CoupledLoopSettings loop_;
  double windup_tolerance_pct_;
  double adapt_delay_s_;
  double since_entry_s_ = 0.0;
  core::RobustNeuroFuzzyController rnfc_;
  Eigen::Vector2d x_;
  Eigen::Vector4d reference_;
  Eigen::Vector2d u_;
  double feed_pct_ = 100.0;
  double spindle_pct_ = 100.0;
};

}  // namespace cncfnn::sim
