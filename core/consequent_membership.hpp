#pragma once
// The asymmetric consequent membership function of Lin, Tsai and Liu (2001),
// eqs. (3)-(7), and the centroid of its alpha-cut. The controller uses the
// closed form that this file derives; the file exists so that the closed form
// is tested against the definition (numeric integration) in one place.

namespace cncfnn::core {

/// Left/right spreads and centre of one consequent B_i^j (eq. 3).
struct ConsequentShape {
  double centre = 0.0;        ///< c_i^j
  double left_spread = 1.0;   ///< a_Li > 0
  double right_spread = 1.0;  ///< a_Ri > 0
};

/// Reshaped membership B~(u) of eq. (4) with credit weight omega > 0:
/// (1 + (omega (c - u) / a_L)^2)^-1 left of c, (1 + (omega (u - c) / a_R)^2)^-1
/// right of it. omega = 1 gives eq. (3).
[[nodiscard]] double reshaped_membership(const ConsequentShape& b, double omega,
                                         double u) noexcept;

/// Left end u_P of the alpha-cut {u : B~(u) >= level}, eq. (A.2);
/// level in (0, 1], omega > 0.
[[nodiscard]] double alpha_cut_left(const ConsequentShape& b, double omega,
                                    double level) noexcept;

/// Right end u_Q of the alpha-cut, eq. (A.3).
[[nodiscard]] double alpha_cut_right(const ConsequentShape& b, double omega,
                                     double level) noexcept;

/// Centroid c~ of the alpha-cut at height `level` (the rule's matching degree
/// A^j), eq. (7): c - (a_LR / omega) sqrt(1/level - 1), a_LR = (a_L - a_R)/2.
[[nodiscard]] double alpha_cut_centroid(const ConsequentShape& b, double omega,
                                        double level) noexcept;

/// The spread term of eq. (10) one rule contributes: A sqrt(1/A - 1) =
/// sqrt(A (1 - A)), written so that A = 0 and A = 1 give 0 without division.
[[nodiscard]] double spread_basis(double level) noexcept;

}  // namespace cncfnn::core
