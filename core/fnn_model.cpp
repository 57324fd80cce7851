#include "core/fnn_model.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/fnn_defaults.hpp"

namespace cncfnn::core {

void FnnModel::validate() const {
  shape.validate();
  if (!params.matches(shape)) throw std::invalid_argument("model parameters do not match its shape");
  if (!params.all_finite()) throw std::invalid_argument("model parameters are not all finite");
  if (!params.anchors_valid()) {
    throw std::invalid_argument("model has an FNN5 anchor outside [-2, 2] or only one of a term's two");
  }
  const long fnn5_terms = static_cast<long>(params.w23.rows());
  if (learner.fnn5_next_term < 0 || learner.fnn5_next_term >= std::max(1L, fnn5_terms)) {
    throw std::invalid_argument("model learner's next FNN5 term " + std::to_string(learner.fnn5_next_term) +
                                " is not one of its " + std::to_string(fnn5_terms) + " FNN5 terms");
  }
  if ((params.sigma.array() <= 0.0).any()) throw std::invalid_argument("model has a width <= 0");
  if (we_initial.rows() != shape.outputs || we_initial.cols() != shape.rules()) {
    throw std::invalid_argument("model initial consequents do not match its shape");
  }
  if (!covariance.empty()) {
    if (static_cast<int>(covariance.size()) != shape.outputs) {
      throw std::invalid_argument("model has " + std::to_string(covariance.size()) +
                                  " covariance matrices for " + std::to_string(shape.outputs) +
                                  " outputs");
    }
    for (const auto& q : covariance) {
      if (q.rows() != shape.rules() || q.cols() != shape.rules()) {
        throw std::invalid_argument("model covariance is not rules x rules");
      }
      if (!q.allFinite()) throw std::invalid_argument("model covariance is not finite");
    }
  }
}

FnnModel make_default_model(const FnnShape& shape, const std::vector<double>& input_gains,
                            const std::vector<double>& output_gains) {
  FnnModel m;
  m.shape = shape;
  m.params = default_params(shape, input_gains, output_gains);
  m.we_initial = m.params.we;
  return m;
}

}  // namespace cncfnn::core
