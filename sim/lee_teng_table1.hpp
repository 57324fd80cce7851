#pragma once
// Lee and Teng's Table 1: the two unstable dead-time plants and the six
// (Am, phi_m) specifications with the paper's (Kc, Ti) and the margins the
// paper reports for them. Paper data, written once for the tests and for
// tools/cncfnn-leeteng (docs/reproduction-lee-teng.md).

#include <array>
#include <cmath>

#include "core/gain_phase_margin.hpp"

namespace cncfnn::sim::lee_teng {

/// e^{-0.2 s} / (s - 1).
[[nodiscard]] inline core::DeadTimePlant first_order_plant() {
  return core::DeadTimePlant::first_order(-1.0, -1.0, 0.2);
}

/// 100 e^{-0.05 s} / (s^2 + 10 s - 5), in the time-constant form of eq. (23):
/// -20 e^{-0.05 s} / ((1 + T1 s)(1 + T2 s)).
[[nodiscard]] inline core::DeadTimePlant second_order_plant() {
  core::DeadTimePlant p;
  const double r1 = -5.0 + std::sqrt(30.0);
  const double r2 = -5.0 - std::sqrt(30.0);
  p.gain = 100.0 / (r1 * r2);
  p.denominator[0] = {-1.0 / r1, 1};
  p.denominator[1] = {-1.0 / r2, 1};
  p.denominator_count = 2;
  p.dead_time_s = 0.05;
  return p;
}

struct Table1Row {
  bool first_order;      ///< which plant: first_order_plant() or second_order_plant()
  double am, phi_deg;    ///< the specification
  double kc, ti_s;       ///< the paper's PI for it
  double paper_am, paper_phi_deg;  ///< the margins the paper reports for that PI
};

inline constexpr std::array<Table1Row, 6> kTable1{{
    {true, 2.0, 30.0, 3.3957, 3.7473, 2.0796, 30.6933},
    {true, 3.0, 35.0, 2.3110, 4.4956, 3.0725, 34.2976},
    {true, 4.0, 30.0, 1.7853, 3.8733, 3.9598, 29.2811},
    {false, 2.0, 25.0, 1.0387, 6.3869, 2.0468, 25.6844},
    {false, 3.2, 40.0, 0.6878, 10.9548, 3.1121, 39.0761},
    {false, 4.0, 45.0, 0.5546, 7.9801, 3.8459, 44.3897},
}};

[[nodiscard]] inline core::DeadTimePlant plant_of(const Table1Row& row) {
  return row.first_order ? first_order_plant() : second_order_plant();
}

}  // namespace cncfnn::sim::lee_teng
