#include "core/fnn_params.hpp"

#include <cmath>
#include <limits>

#include "core/fnn5_membership.hpp"

namespace cncfnn::core {

FnnParams::FnnParams(const FnnShape& shape)
    : wa(Eigen::VectorXd::Zero(shape.inputs)),
      centre(Eigen::MatrixXd::Zero(shape.inputs, shape.terms)),
      sigma(Eigen::MatrixXd::Zero(shape.inputs, shape.terms)),
      we(Eigen::MatrixXd::Zero(shape.outputs, shape.rules())),
      wf(Eigen::VectorXd::Zero(shape.outputs)) {
  if (shape.any_fnn5()) {
    w23.resize(static_cast<Eigen::Index>(shape.fnn5_inputs()) * shape.terms, kFnn5Components);
    const Fnn5Membership gaussian(0.0, 1.0, kFnn5Components);
    for (int k = 0; k < kFnn5Components; ++k) {
      w23.col(k).setConstant(gaussian.weights()[static_cast<std::size_t>(k)]);
    }
    fnn5_anchor.setConstant(w23.rows(), 2, std::numeric_limits<double>::quiet_NaN());
  }
}

bool FnnParams::anchors_valid() const noexcept {
  constexpr double kEdge = 2.0 + 1e-9;
  for (Eigen::Index r = 0; r < fnn5_anchor.rows(); ++r) {
    const double lo = fnn5_anchor(r, 0), hi = fnn5_anchor(r, 1);
    if (std::isnan(lo) && std::isnan(hi)) continue;
    if (!(std::abs(lo) <= kEdge) || !(std::abs(hi) <= kEdge)) return false;
  }
  return true;
}

bool FnnParams::all_finite() const noexcept {
  return wa.allFinite() && centre.allFinite() && sigma.allFinite() && we.allFinite() &&
         wf.allFinite() && w23.allFinite();
}

void FnnParams::set_zero() noexcept {
  wa.setZero();
  centre.setZero();
  sigma.setZero();
  we.setZero();
  wf.setZero();
  w23.setZero();
}

bool FnnParams::matches(const FnnShape& shape) const noexcept {
  return wa.size() == shape.inputs && centre.rows() == shape.inputs &&
         centre.cols() == shape.terms && sigma.rows() == shape.inputs &&
         sigma.cols() == shape.terms && we.rows() == shape.outputs &&
         we.cols() == shape.rules() && wf.size() == shape.outputs &&
         (shape.any_fnn5()
              ? w23.rows() == static_cast<Eigen::Index>(shape.fnn5_inputs()) * shape.terms &&
                    w23.cols() == kFnn5Components && fnn5_anchor.rows() == w23.rows() &&
                    fnn5_anchor.cols() == 2
              : w23.size() == 0 && fnn5_anchor.size() == 0);
}

}  // namespace cncfnn::core
