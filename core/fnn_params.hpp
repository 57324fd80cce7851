#pragma once
// The trainable parameters of a Zhou-Li-Jin network, one struct so that a
// snapshot, a rejected update or a warm start is a plain assignment. A gradient
// has the same layout.

#include <Eigen/Core>

#include "core/fnn_shape.hpp"

namespace cncfnn::core {

/// Components per FNN5 term in the Zhou network (Lee-Teng's default N).
inline constexpr int kFnn5Components = 9;

struct FnnParams {
  Eigen::VectorXd wa;      ///< n input scaling gains, layer B (universe units per input unit)
  Eigen::MatrixXd centre;  ///< n x T membership centres, layer C (universe units)
  Eigen::MatrixXd sigma;   ///< n x T membership widths, layer C (universe units)
  Eigen::MatrixXd we;      ///< m x S singleton consequents, layer F (universe units)
  Eigen::VectorXd wf;      ///< m output gains, layer G (output units per universe unit)
  /// FNN5 terms only (MembershipKind::kFnn5): (n T) x kFnn5Components weights
  /// of the small Gaussians of term j of input i in row i T + j; 0 x 0 for
  /// Gaussian terms. The expansion is scale free, so FnnParams(shape) fills
  /// every row with the fit of the plain Gaussian (core/fnn5_membership.hpp).
  Eigen::MatrixXd w23;

  FnnParams() = default;
  /// Zero-filled, sized for `shape`.
  explicit FnnParams(const FnnShape& shape);

  [[nodiscard]] bool all_finite() const noexcept;
  /// Sets every entry to zero without reallocating.
  void set_zero() noexcept;
  /// Same sizes as `shape` asks for.
  [[nodiscard]] bool matches(const FnnShape& shape) const noexcept;
};

}  // namespace cncfnn::core
