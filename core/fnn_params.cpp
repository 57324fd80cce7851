#include "core/fnn_params.hpp"

namespace cncfnn::core {

FnnParams::FnnParams(const FnnShape& shape)
    : wa(Eigen::VectorXd::Zero(shape.inputs)),
      centre(Eigen::MatrixXd::Zero(shape.inputs, shape.terms)),
      sigma(Eigen::MatrixXd::Zero(shape.inputs, shape.terms)),
      we(Eigen::MatrixXd::Zero(shape.outputs, shape.rules())),
      wf(Eigen::VectorXd::Zero(shape.outputs)) {}

bool FnnParams::all_finite() const noexcept {
  return wa.allFinite() && centre.allFinite() && sigma.allFinite() && we.allFinite() &&
         wf.allFinite();
}

void FnnParams::set_zero() noexcept {
  wa.setZero();
  centre.setZero();
  sigma.setZero();
  we.setZero();
  wf.setZero();
}

bool FnnParams::matches(const FnnShape& shape) const noexcept {
  return wa.size() == shape.inputs && centre.rows() == shape.inputs &&
         centre.cols() == shape.terms && sigma.rows() == shape.inputs &&
         sigma.cols() == shape.terms && we.rows() == shape.outputs &&
         we.cols() == shape.rules() && wf.size() == shape.outputs;
}

}  // namespace cncfnn::core
