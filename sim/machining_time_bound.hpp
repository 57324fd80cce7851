#pragma once
// A lower bound on the machining time any feed controller can reach on a
// scenario without letting the tooth-peak force above a given limit.
//
// In the force model the force at a tool position depends only on the feed
// per tooth there and then (quasi-static: chip thickness from the present
// feed) and grows with it. So at each position x the feed cannot exceed the
// one whose peak resultant over a revolution, with the axis at x, equals the
// limit; nor the supervisor's FMAX; and in air (less than the cut-detection
// force even at FMAX) the supervisor runs FIDL. Integrating dx / feed over
// the path gives a time no controller can beat: the drive's dead time, lag
// and acceleration limit, the PMC scan and any overshoot only make it slower.
// It shows how much of a machining-time goal the scenario's geometry leaves
// to any controller (docs/reproduction.md).

#include "sim/scenario.hpp"

namespace cncfnn::sim {

struct MachiningTimeBound {
  double time_s = 0.0;      ///< path start to end
  double air_time_s = 0.0;  ///< of which in air (at FIDL)
};

/// Throws std::invalid_argument if force_limit_n <= 0 or step_mm <= 0.
[[nodiscard]] MachiningTimeBound machining_time_bound(const Scenario& scenario, double force_limit_n,
                                                      double step_mm = 0.5);

}  // namespace cncfnn::sim
