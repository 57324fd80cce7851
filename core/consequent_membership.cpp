#include "core/consequent_membership.hpp"

#include <algorithm>
#include <cmath>

namespace cncfnn::core {
namespace {

// sqrt(1/A - 1): how far (in spread units) the cut at height A sits from c.
double cut_half_width(double level) noexcept {
  return std::sqrt(std::max(0.0, 1.0 / level - 1.0));
}

}  // namespace

double reshaped_membership(const ConsequentShape& b, double omega, double u) noexcept {
  const double z = u <= b.centre ? omega * (b.centre - u) / b.left_spread
                                 : omega * (u - b.centre) / b.right_spread;
  return 1.0 / (1.0 + z * z);
}

double alpha_cut_left(const ConsequentShape& b, double omega, double level) noexcept {
  return b.centre - b.left_spread / omega * cut_half_width(level);
}

double alpha_cut_right(const ConsequentShape& b, double omega, double level) noexcept {
  return b.centre + b.right_spread / omega * cut_half_width(level);
}

double alpha_cut_centroid(const ConsequentShape& b, double omega, double level) noexcept {
  const double a_lr = 0.5 * (b.left_spread - b.right_spread);
  return b.centre - a_lr / omega * cut_half_width(level);
}

double spread_basis(double level) noexcept {
  return std::sqrt(std::max(0.0, level * (1.0 - level)));
}

}  // namespace cncfnn::core
