#pragma once
// The error wall: a non-linear scaling of the FNN's force error input e
// (layers A-B of the paper take x = e; this is applied before them).
//
//     e_w = e                                  for |e| <= w |F_ref|
//     e_w = e + sign(e) k (|e| - w |F_ref|)    beyond
//
// Inside the band (w: error_wall_pct / 100) the controller is the fixed
// scaling's, the shipped PI near ZO, so the small-signal loop (and the
// hunting fix, docs/adaptation.md) is unchanged; beyond it the rule surface
// is (1 + k) times steeper in e, which is the stronger reaction to a step-up
// the wide error range took away. Continuous, odd, monotone; k = 0 is the
// identity. Depends on the reference only through the band, so one setting
// fits forces from 200 to 1700 N.

namespace cncfnn::core {

/// e_w for force error `error_n`, reference `reference_n` (its magnitude sets
/// the band), band `wall_fraction` (>= 0) and extra slope `gain` (>= 0).
[[nodiscard]] double error_behind_wall(double error_n, double reference_n, double wall_fraction,
                                       double gain) noexcept;

/// d e_w / d e at `error_n`: 1 inside the band, 1 + gain beyond (at the band
/// edge the right-hand slope, 1 + gain).
[[nodiscard]] double error_wall_slope(double error_n, double reference_n, double wall_fraction,
                                      double gain) noexcept;

}  // namespace cncfnn::core
