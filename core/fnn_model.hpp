#pragma once
// Everything a learned model is: structure, parameters, the consequents it
// started from (for the rule table's stars), and the learner's state. This is
// what gets saved, loaded and warm-started.

#include <vector>

#include <Eigen/Core>

#include "core/combined_learner.hpp"
#include "core/fnn_params.hpp"
#include "core/fnn_shape.hpp"

namespace cncfnn::core {

struct FnnModel {
  FnnShape shape;
  FnnParams params;
  Eigen::MatrixXd we_initial;               ///< m x S consequents before any learning
  LearnerState learner;
  std::vector<Eigen::MatrixXd> covariance;  ///< per output S x S RLS covariance; empty = Q_0

  /// Throws std::invalid_argument naming the first inconsistent part.
  void validate() const;
};

/// The paper's default model (fnn_defaults.hpp) with the given gains.
[[nodiscard]] FnnModel make_default_model(const FnnShape& shape, const std::vector<double>& input_gains,
                                          const std::vector<double>& output_gains);

}  // namespace cncfnn::core
