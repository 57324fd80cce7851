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
  /// FNN5 terms only: the weights of the kFnn5Components small Gaussians of
  /// each term of each FNN5 input, one row per term, and rows for those terms
  /// only (compact): term j of input i is row FnnShape::fnn5_row(i, j) =
  /// (FNN5 inputs before i) T + j, so (f T) x kFnn5Components for f FNN5
  /// inputs, and 0 x 0 when every input is Gaussian. With every input FNN5
  /// that is row i T + j, the layout of model format 1. Compact rather than
  /// n T rows with unused Gaussian rows: no dead parameters in the learner's
  /// bound, in snapshots or in model files. The expansion is scale free, so
  /// FnnParams(shape) fills every row with the fit of the plain Gaussian
  /// (core/fnn5_membership.hpp).
  Eigen::MatrixXd w23;
  /// FNN5 terms only, one row per w23 row: the eq. (22) anchors x_lo, x_hi
  /// (columns 0, 1) of the kNormalised form, value = (e(x) - e(x_lo)) /
  /// (e(x_hi) - e(x_lo)), as (x - centre) / sigma (Fnn5Membership::anchor_lo).
  /// Not trained and not part of a gradient: FnnNetwork re-locates them (one
  /// term per learning update) and writes them here, so that a snapshot, a
  /// checkpoint or a saved model carries the network exactly. NaN = "not
  /// located": FnnParams(shape) fills NaN and FnnNetwork::set_params()
  /// locates such rows. (w23.rows()) x 2, 0 x 0 without FNN5 inputs.
  Eigen::MatrixXd fnn5_anchor;

  FnnParams() = default;
  /// Zero-filled, sized for `shape` (w23: the Gaussian fit; fnn5_anchor: NaN).
  explicit FnnParams(const FnnShape& shape);

  /// The trained parameters are finite (fnn5_anchor may be NaN: anchors_valid()).
  [[nodiscard]] bool all_finite() const noexcept;
  /// Each fnn5_anchor row is either NaN, NaN (not located) or two finite
  /// values in [-2, 2] (up to rounding: 1e-9), the term's interval.
  [[nodiscard]] bool anchors_valid() const noexcept;
  /// Sets every trained entry to zero without reallocating (a gradient's
  /// reset; fnn5_anchor is no gradient and is left as it is).
  void set_zero() noexcept;
  /// Same sizes as `shape` asks for (w23, fnn5_anchor: rows for its FNN5 inputs only).
  [[nodiscard]] bool matches(const FnnShape& shape) const noexcept;
};

}  // namespace cncfnn::core
