#pragma once
#include <array>
#include <complex>
#include <type_traits>

namespace cncfnn::core {

/// A factor (1 + time_constant_s * s)^power; a negative time constant is a
/// right-half-plane root (e.g. 1 / (1 - s) has time_constant_s = -1).
struct LagFactor {
  double time_constant_s = 0.0;
  int power = 1;
};

/// Plant of Lee-Teng eq. (23): K prod (1 + w_n s)^n e^{-L s} / prod (1 + w_d s)^d.
struct DeadTimePlant {
  static constexpr int kMaxFactors = 8;
  double gain = 1.0;
  std::array<LagFactor, kMaxFactors> numerator{};
  int numerator_count = 0;
  std::array<LagFactor, kMaxFactors> denominator{};
  int denominator_count = 0;
  double dead_time_s = 0.0;

  /// K e^{-L s} / (1 + T s); T < 0 gives the unstable first-order plant.
  static DeadTimePlant first_order(double gain, double time_constant_s, double dead_time_s);
  /// Throws std::invalid_argument (naming the field) unless: finite values,
  /// gain != 0, dead time >= 0, no zero time constant, powers >= 1, counts in
  /// range, and strictly proper (numerator degree < denominator degree).
  void validate() const;
  /// Number of open-loop poles in the right half plane.
  [[nodiscard]] int unstable_pole_count() const noexcept;
  [[nodiscard]] std::complex<double> response(double w_rad_s) const noexcept;
};
static_assert(std::is_trivially_copyable_v<DeadTimePlant>);

/// Gc(s) = kc (1 + 1 / (ti_s s)), eq. (24).
struct PiGains {
  double kc = 1.0;
  double ti_s = 1.0;
};

/// Margins of the loop Gc(s) Gp(s), eqs. (25)-(28), with every crossover found
/// by bracketing on a dense frequency grid and bisection to machine precision.
/// Phase is the continuous (unwrapped) phase of the factors, so -pi means
/// -pi + 2 pi k for any k. Conventions (those of Ho and Xu for unstable
/// processes): the phase margin is taken at the highest gain crossover w_g;
/// the gain margin at the first phase crossover above w_g (the "upper" gain
/// margin, > 1 for a stable loop); the lower gain margin (< 1, only with an
/// open-loop unstable plant) at the last phase crossover below the lowest gain
/// crossover. Angles in radians.
struct GainPhaseMargins {
  bool has_gain_crossover = false;
  bool has_phase_crossover = false;
  double gain_crossover_rad_s = 0.0;
  double phase_margin_rad = 0.0;
  double phase_crossover_rad_s = 0.0;
  double gain_margin = 0.0;
  bool has_lower_gain_margin = false;
  double lower_phase_crossover_rad_s = 0.0;
  double lower_gain_margin = 0.0;
  int gain_crossover_count = 0;
  /// Closed-loop poles in the right half plane, from the Nyquist criterion
  /// (winding of 1 + L(jw) plus the open-loop unstable poles).
  int closed_loop_unstable_poles = 0;
  [[nodiscard]] bool valid() const noexcept { return has_gain_crossover && has_phase_crossover; }
  [[nodiscard]] bool stable() const noexcept { return closed_loop_unstable_poles == 0; }
};

/// Throws std::invalid_argument for an invalid plant or kc == 0 or ti_s <= 0.
[[nodiscard]] GainPhaseMargins compute_margins(const DeadTimePlant& plant, const PiGains& pi);

/// Solutions of the inverse problem (Am, phi_m) -> (Kc, Ti).
struct PiFromMargins {
  static constexpr int kMaxSolutions = 8;
  int count = 0;  ///< 0: no PI controller achieves the specification
  std::array<PiGains, kMaxSolutions> solutions{};
  std::array<bool, kMaxSolutions> stable{};
  /// Index of the preferred solution: the stable one with the largest Ti (the
  /// gentlest integral action); -1 if no solution is stable.
  int preferred = -1;
};

/// Finds every (Kc, Ti) with Ti in [ti_min_s, ti_max_s] whose margins are
/// exactly (gain_margin, phase_margin_rad): Kc follows from Am in closed form
/// for each Ti (Am is proportional to 1 / Kc at fixed Ti), and phi_m(Ti) is
/// bracketed on a log grid and bisected. Throws std::invalid_argument for a bad
/// plant, gain_margin <= 1, phase_margin_rad outside (0, pi) or a bad Ti range.
[[nodiscard]] PiFromMargins pi_from_margins(const DeadTimePlant& plant, double gain_margin,
                                            double phase_margin_rad, double ti_min_s,
                                            double ti_max_s);

/// Ho, Hang and Cao (1995) analytic PI tuning for K e^{-L s} / (1 + T s),
/// arctan(x) ~ pi/2 - pi/(4x); for T < 0 (unstable pole, Ho and Xu 1998) the
/// same derivation gives 1/Ti = 2 w_p - 4 w_p^2 L / pi - 1/|T|. Throws
/// std::invalid_argument for a plant that is not first order with dead time.
[[nodiscard]] PiGains ho_hang_cao_pi(const DeadTimePlant& plant, double gain_margin,
                                     double phase_margin_rad);

}  // namespace cncfnn::core
