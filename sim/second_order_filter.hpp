#pragma once
// Unity-gain second-order system wn^2 / (s^2 + 2 zeta wn s + wn^2), discretised
// exactly for a zero-order-hold input at a fixed step. Used for the
// dynamometer's structural resonance (light damping) and the charge
// amplifier's low-pass (zeta = 1/sqrt(2), Butterworth).

namespace cncfnn::sim {

class SecondOrderFilter {
 public:
  /// natural_frequency_hz > 0, 0 < damping_ratio < 1, dt_s > 0.
  SecondOrderFilter(double natural_frequency_hz, double damping_ratio, double dt_s);

  /// Advance one step with input u held over the step; returns the output.
  double step(double u) noexcept;
  /// Set the state to the steady state of a constant input.
  void reset(double value) noexcept;
  [[nodiscard]] double output() const noexcept { return x1_; }

 private:
  // x(k+1) = Phi x(k) + Gamma u(k); output x1.
  double phi11_ = 0, phi12_ = 0, phi21_ = 0, phi22_ = 0;
  double gamma1_ = 0, gamma2_ = 0;
  double x1_ = 0, x2_ = 0;
};

}  // namespace cncfnn::sim
