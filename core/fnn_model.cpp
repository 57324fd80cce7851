#include "core/fnn_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/fnn_defaults.hpp"

namespace cncfnn::core {

namespace {

std::string shown(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// Throws naming the field and element of the first non-finite value
/// ("model params.sigma(0, 3) = nan: must be finite").
void require_finite(const Eigen::Ref<const Eigen::MatrixXd>& m, const std::string& field) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!std::isfinite(m(r, c))) {
        const std::string at = m.cols() == 1 ? std::to_string(r) : std::to_string(r) + ", " + std::to_string(c);
        throw std::invalid_argument("model " + field + "(" + at + ") = " + shown(m(r, c)) + ": must be finite");
      }
    }
  }
}

}  // namespace

void FnnModel::validate() const {
  shape.validate();
  if (!params.matches(shape)) throw std::invalid_argument("model parameters do not match its shape");
  require_finite(params.wa, "params.wa");
  require_finite(params.centre, "params.centre");
  require_finite(params.sigma, "params.sigma");
  require_finite(params.w23, "params.w23");
  require_finite(params.wf, "params.wf");
  require_finite(params.we, "params.we");
  // The learner's filtered cost decides its phase: NaN would keep it in EBP
  // for ever (no comparison is true); it is a filtered squared error, >= 0.
  if (!(std::isfinite(learner.cost_filtered) && learner.cost_filtered >= 0.0)) {
    throw std::invalid_argument("model learner.cost_filtered = " + shown(learner.cost_filtered) +
                                ": must be finite and >= 0");
  }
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
  require_finite(we_initial, "we_initial");
  if (!covariance.empty()) {
    if (static_cast<int>(covariance.size()) != shape.outputs) {
      throw std::invalid_argument("model has " + std::to_string(covariance.size()) +
                                  " covariance matrices for " + std::to_string(shape.outputs) +
                                  " outputs");
    }
    for (std::size_t k = 0; k < covariance.size(); ++k) {
      const auto& q = covariance[k];
      if (q.rows() != shape.rules() || q.cols() != shape.rules()) {
        throw std::invalid_argument("model covariance is not rules x rules");
      }
      require_finite(q, "covariance[" + std::to_string(k) + "]");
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
