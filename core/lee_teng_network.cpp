#include "core/lee_teng_network.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

// Parameter groups, each with its own learning rate.
enum Group : int { kW45 = 0, kW23 = 1, kZeta = 2, kCentre = 3, kSigma = 4, kGroups = 5 };

std::array<double, kGroups> rate_array(const LeeTengRates& r) noexcept {
  return {r.w45, r.w23, r.zeta, r.centre, r.sigma};
}

constexpr double kMinSigma = 1e-6;

}  // namespace

LeeTengNetwork::LeeTengNetwork(std::span<const LeeTengInputSpec> inputs,
                               const LeeTengOptions& options)
    : inputs_(inputs.begin(), inputs.end()), normalisation_(options.normalisation) {
  if (inputs_.empty() || inputs_.size() > static_cast<std::size_t>(kMaxInputs)) {
    throw std::invalid_argument("LeeTengNetwork: need 1 to " + std::to_string(kMaxInputs) +
                                " inputs, got " + std::to_string(inputs_.size()));
  }
  if (!(options.sigma_per_spacing > 0.0)) {
    throw std::invalid_argument("LeeTengNetwork: sigma_per_spacing must be > 0");
  }
  rule_count_ = 1;
  for (std::size_t i = 0; i < inputs_.size(); ++i) {
    const LeeTengInputSpec& in = inputs_[i];
    const std::string where = "LeeTengNetwork: input " + std::to_string(i) + ": ";
    if (in.terms < 2) {
      throw std::invalid_argument(where + "terms = " + std::to_string(in.terms) + ": must be >= 2");
    }
    if (!std::isfinite(in.lower) || !std::isfinite(in.upper) || !(in.lower < in.upper)) {
      throw std::invalid_argument(where + "need finite lower < upper");
    }
    term_offset_.push_back(static_cast<int>(terms_.size()));
    const double spacing = (in.upper - in.lower) / (in.terms - 1);
    for (int t = 0; t < in.terms; ++t) {
      Term term;
      term.kind = in.kind;
      term.centre = in.lower + spacing * t;
      term.sigma = options.sigma_per_spacing * spacing;
      if (in.kind == LeeTengTermKind::kFnn5) {
        term.fnn5 = Fnn5Membership(term.centre, term.sigma, options.fnn5_components,
                                   options.fnn5_component_sigma_ratio);
        term.fnn5.set_form(options.fnn5_form);
        // Normalise over the reachable part of the interval from the start.
        (void)term.fnn5.normalise(options.normalisation, in.lower, in.upper);
      }
      terms_.push_back(term);
      term_input_.push_back(static_cast<int>(i));
    }
    rule_count_ *= in.terms;
  }

  const int n = input_count();
  rule_terms_.resize(static_cast<std::size_t>(rule_count_) * static_cast<std::size_t>(n));
  for (int j = 0; j < rule_count_; ++j) {
    int rest = j;  // mixed radix, last input fastest
    for (int i = n - 1; i >= 0; --i) {
      const int terms = inputs_[static_cast<std::size_t>(i)].terms;
      rule_terms_[static_cast<std::size_t>(j * n + i)] = term_index(i, rest % terms);
      rest /= terms;
    }
  }
  // Consequents start at zero: deterministic, and y is linear in w45.
  w45_.assign(static_cast<std::size_t>(rule_count_), 0.0);

  parameter_count_ = rule_count_;
  param_group_.assign(static_cast<std::size_t>(rule_count_), kW45);
  for (const Term& term : terms_) {
    term_param_offset_.push_back(parameter_count_);
    if (term.kind == LeeTengTermKind::kGaussian) {
      param_group_.push_back(kCentre);
      param_group_.push_back(kSigma);
      parameter_count_ += 2;
    } else {
      for (int k = 0; k < term.fnn5.component_count(); ++k) {
        param_group_.push_back(kW23);
      }
      param_group_.push_back(kZeta);
      parameter_count_ += term.fnn5.component_count() + 1;
    }
  }
  mu_.assign(terms_.size(), 0.0);
  o4_.assign(static_cast<std::size_t>(rule_count_), 0.0);
  d_y_d_mu_.assign(terms_.size(), 0.0);
  grad_.assign(static_cast<std::size_t>(parameter_count_), 0.0);
  theta_.assign(static_cast<std::size_t>(parameter_count_), 0.0);
}

double LeeTengNetwork::term_value(const Term& term, double x) const noexcept {
  if (term.kind == LeeTengTermKind::kFnn5) {
    return term.fnn5.value(x);
  }
  const double d = (x - term.centre) / term.sigma;
  return std::exp(-d * d);
}

void LeeTengNetwork::forward(std::span<const double> x) const noexcept {
  for (std::size_t t = 0; t < terms_.size(); ++t) {
    mu_[t] = term_value(terms_[t], x[static_cast<std::size_t>(term_input_[t])]);
  }
  const int n = input_count();
  for (int j = 0; j < rule_count_; ++j) {
    double p = 1.0;
    for (int i = 0; i < n; ++i) {
      p *= mu_[static_cast<std::size_t>(rule_terms_[static_cast<std::size_t>(j * n + i)])];
    }
    o4_[static_cast<std::size_t>(j)] = p;
  }
}

double LeeTengNetwork::evaluate(std::span<const double> x) const noexcept {
  forward(x);
  double y = 0.0;
  for (int j = 0; j < rule_count_; ++j) {
    y += w45_[static_cast<std::size_t>(j)] * o4_[static_cast<std::size_t>(j)];
  }
  return y;
}

double LeeTengNetwork::gradient(std::span<const double> x, std::span<double> dy_dtheta) const noexcept {
  const double y = evaluate(x);
  const int n = input_count();
  for (double& d : d_y_d_mu_) {
    d = 0.0;
  }
  // Eq. (8): dy/dw45_j = O4_j. Eq. (9): dy/dmu_t = sum over rules using t of
  // w45_j prod_{i' != i} mu (explicit product, no division: mu may be 0).
  for (int j = 0; j < rule_count_; ++j) {
    dy_dtheta[static_cast<std::size_t>(j)] = o4_[static_cast<std::size_t>(j)];
    const int* rt = &rule_terms_[static_cast<std::size_t>(j * n)];
    for (int i = 0; i < n; ++i) {
      double others = w45_[static_cast<std::size_t>(j)];
      for (int i2 = 0; i2 < n; ++i2) {
        if (i2 != i) {
          others *= mu_[static_cast<std::size_t>(rt[i2])];
        }
      }
      d_y_d_mu_[static_cast<std::size_t>(rt[i])] += others;
    }
  }
  Fnn5Gradient g;
  for (std::size_t t = 0; t < terms_.size(); ++t) {
    const Term& term = terms_[t];
    const double xi = x[static_cast<std::size_t>(term_input_[t])];
    const double dmu = d_y_d_mu_[t];
    auto p = static_cast<std::size_t>(term_param_offset_[t]);
    if (term.kind == LeeTengTermKind::kGaussian) {
      const double mu = mu_[t];
      const double d = xi - term.centre;
      const double s2 = term.sigma * term.sigma;
      dy_dtheta[p] = dmu * mu * 2.0 * d / s2;
      dy_dtheta[p + 1] = dmu * mu * 2.0 * d * d / (s2 * term.sigma);
    } else {
      term.fnn5.gradient(xi, g);
      const int count = term.fnn5.component_count();
      for (int k = 0; k < count; ++k) {
        dy_dtheta[p + static_cast<std::size_t>(k)] = dmu * g.d_weights[static_cast<std::size_t>(k)];
      }
      dy_dtheta[p + static_cast<std::size_t>(count)] = dmu * g.d_zeta;
    }
  }
  return y;
}

void LeeTengNetwork::parameters(std::span<double> out) const noexcept {
  for (int j = 0; j < rule_count_; ++j) {
    out[static_cast<std::size_t>(j)] = w45_[static_cast<std::size_t>(j)];
  }
  for (std::size_t t = 0; t < terms_.size(); ++t) {
    const Term& term = terms_[t];
    auto p = static_cast<std::size_t>(term_param_offset_[t]);
    if (term.kind == LeeTengTermKind::kGaussian) {
      out[p] = term.centre;
      out[p + 1] = term.sigma;
    } else {
      const auto w = term.fnn5.weights();
      for (std::size_t k = 0; k < w.size(); ++k) {
        out[p + k] = w[k];
      }
      out[p + w.size()] = term.fnn5.zeta();
    }
  }
}

void LeeTengNetwork::set_parameters(std::span<const double> in) noexcept {
  for (int j = 0; j < rule_count_; ++j) {
    w45_[static_cast<std::size_t>(j)] = in[static_cast<std::size_t>(j)];
  }
  for (std::size_t t = 0; t < terms_.size(); ++t) {
    Term& term = terms_[t];
    auto p = static_cast<std::size_t>(term_param_offset_[t]);
    if (term.kind == LeeTengTermKind::kGaussian) {
      term.centre = in[p];
      term.sigma = in[p + 1] > kMinSigma ? in[p + 1] : kMinSigma;
    } else {
      auto w = term.fnn5.weights();
      for (std::size_t k = 0; k < w.size(); ++k) {
        w[k] = in[p + k];
      }
      term.fnn5.set_zeta(in[p + w.size()]);
    }
  }
}

LeeTengStep LeeTengNetwork::train_step(std::span<const double> x, double target,
                                       const LeeTengTraining& training) noexcept {
  LeeTengStep step;
  step.output = gradient(x, grad_);
  step.error = target - step.output;
  const auto rates = rate_array(training.rates);
  double sum = 0.0;  // Theorem 1: sum_g eta_g |dy/dtheta_g|^2
  for (std::size_t p = 0; p < grad_.size(); ++p) {
    sum += rates[static_cast<std::size_t>(param_group_[p])] * grad_[p] * grad_[p];
  }
  double scale = 1.0;
  if (sum > 0.0) {
    if (training.rule == LeeTengRateRule::kOptimal) {
      scale = std::min(training.relaxation / sum, training.max_rate_scale);
    } else if (!(sum < kTheorem1Limit)) {
      scale = 1.0 / sum;  // eta*: the optimum of Section 3
    }
  }
  step.rate_scale = scale;
  step.convergence_sum = scale * sum;
  parameters(theta_);
  // Eqs. (10), (11): theta += eta e dy/dtheta.
  for (std::size_t p = 0; p < grad_.size(); ++p) {
    theta_[p] += scale * rates[static_cast<std::size_t>(param_group_[p])] * step.error * grad_[p];
  }
  set_parameters(theta_);
  return step;
}

double LeeTengNetwork::train_epoch(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                                   const LeeTengTraining& training) {
  if (inputs.cols() != input_count() || inputs.rows() != targets.size()) {
    throw std::invalid_argument("LeeTengNetwork::train_epoch: inputs must be samples x " +
                                std::to_string(input_count()) + " and match targets");
  }
  std::array<double, kMaxInputs> x{};
  double worst = 0.0;
  const std::span<const double> xs(x.data(), static_cast<std::size_t>(input_count()));
  for (Eigen::Index s = 0; s < inputs.rows(); ++s) {
    for (int i = 0; i < input_count(); ++i) {
      x[static_cast<std::size_t>(i)] = inputs(s, i);
    }
    const LeeTengStep st = train_step(xs, targets(s), training);
    worst = st.convergence_sum > worst ? st.convergence_sum : worst;
  }
  if (training.normalise_each_epoch) {
    normalise_memberships();
  }
  return worst;
}

void LeeTengNetwork::normalise_memberships() noexcept {
  const int n = input_count();
  for (std::size_t t = 0; t < terms_.size(); ++t) {
    Term& term = terms_[t];
    if (term.kind != LeeTengTermKind::kFnn5) {
      continue;
    }
    // Over the part of the term's interval inside the input's range: outside
    // it no sample constrains the expansion, and its extrema there would set
    // the shift from values the network never sees.
    const int i = term_input_[t];
    const LeeTengInputSpec& in = inputs_[static_cast<std::size_t>(i)];
    const Fnn5NormaliseResult r = term.fnn5.normalise(normalisation_, in.lower, in.upper);
    if (!r.applied) {
      continue;
    }
    // Eq. (22): the scale moves into w45 of every rule that uses the term.
    for (int j = 0; j < rule_count_; ++j) {
      if (rule_terms_[static_cast<std::size_t>(j * n + i)] == static_cast<int>(t)) {
        w45_[static_cast<std::size_t>(j)] *= r.scale;
      }
    }
  }
}

double LeeTengNetwork::mse(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets) const {
  if (inputs.cols() != input_count() || inputs.rows() != targets.size() || targets.size() == 0) {
    throw std::invalid_argument("LeeTengNetwork::mse: inputs must be samples x " +
                                std::to_string(input_count()) + " and match targets");
  }
  std::array<double, kMaxInputs> x{};
  const std::span<const double> xs(x.data(), static_cast<std::size_t>(input_count()));
  double sum = 0.0;
  for (Eigen::Index s = 0; s < inputs.rows(); ++s) {
    for (int i = 0; i < input_count(); ++i) {
      x[static_cast<std::size_t>(i)] = inputs(s, i);
    }
    const double e = targets(s) - evaluate(xs);
    sum += e * e;
  }
  return sum / static_cast<double>(targets.size());
}

double LeeTengNetwork::membership(int input, int term, double x) const noexcept {
  return term_value(terms_[static_cast<std::size_t>(term_index(input, term))], x);
}

const Fnn5Membership* LeeTengNetwork::fnn5_term(int input, int term) const noexcept {
  const Term& t = terms_[static_cast<std::size_t>(term_index(input, term))];
  return t.kind == LeeTengTermKind::kFnn5 ? &t.fnn5 : nullptr;
}

}  // namespace cncfnn::core
