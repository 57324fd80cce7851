#include "core/fnn_network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#if defined(CNCFNN_HAVE_AVX2_KERNEL)
#include "core/gaussian_min_2x7_avx2.hpp"
#endif

namespace cncfnn::core {

FnnNetwork::FnnNetwork(const FnnShape& shape)
    : shape_(shape),
      rules_((shape.validate(), shape.rules())),
      kernel_(best_forward_kernel(shape)),
      params_(shape) {
  if (shape.any_fnn5()) {
    // Evaluators only; their centre, sigma and weights come from params_ on use.
    const std::vector<double> zero(kFnn5Components, 0.0);
    Fnn5Membership term(0.0, 1.0, Fnn5Membership::kDefaultComponentSigmaRatio, zero, 0.0);
    term.set_form(Fnn5Form::kNormalised);
    fnn5_.assign(static_cast<std::size_t>(shape.fnn5_inputs() * shape.terms), term);
    fnn5_clamped_.assign(fnn5_.size(), 0);
    int k = 0;
    for (int i = 0; i < shape.inputs; ++i) {
      if (shape.membership_of(i) == MembershipKind::kFnn5) fnn5_input_[static_cast<std::size_t>(k++)] = i;
    }
  }
  const int n = shape_.inputs;
  int stride = 1;
  for (int i = n - 1; i >= 0; --i) {
    stride_[static_cast<std::size_t>(i)] = stride;
    stride *= shape_.terms;
  }
  x_used_ = Eigen::VectorXd::Zero(n);
  u_ = Eigen::VectorXd::Zero(n);
  mu_ = Eigen::MatrixXd::Zero(n, shape_.terms);
  d_ = Eigen::VectorXd::Zero(rules_);
  p_ = Eigen::VectorXd::Zero(rules_);
  f_ = Eigen::VectorXd::Zero(shape_.outputs);
  out_ = Eigen::VectorXd::Zero(shape_.outputs);
  gf_ = Eigen::VectorXd::Zero(shape_.outputs);
  dp_ = Eigen::VectorXd::Zero(rules_);
  dmu_ = Eigen::MatrixXd::Zero(n, shape_.terms);
  refresh_fnn5_extrema();
}

FnnNetwork::FnnNetwork(const FnnShape& shape, const FnnParams& params) : FnnNetwork(shape) {
  set_params(params);
}

void FnnNetwork::set_params(const FnnParams& params) {
  if (!params.matches(shape_)) {
    throw std::invalid_argument("FnnNetwork: parameter sizes do not match the network shape");
  }
  params_.wa = params.wa;
  params_.centre = params.centre;
  params_.sigma = params.sigma;
  params_.we = params.we;
  params_.wf = params.wf;
  params_.w23 = params.w23;
  params_.fnn5_anchor = params.fnn5_anchor;  // equal sizes (matches()): no allocation
  locate_unset_fnn5_anchors();
}

void FnnNetwork::locate_unset_fnn5_anchors() noexcept {
  for (int t = 0; t < fnn5_term_count(); ++t) {
    if (!std::isfinite(params_.fnn5_anchor(t, 0)) || !std::isfinite(params_.fnn5_anchor(t, 1))) {
      refresh_fnn5_extrema(t);
    }
  }
}

void FnnNetwork::refresh_fnn5_extrema(int term) noexcept {
  if (term < 0 || term >= fnn5_term_count()) return;
  // Whole interval (eq. 22); normalise() in the kNormalised form only moves x_lo, x_hi.
  Fnn5Membership& m = fnn5_term(term);
  m.normalise(Fnn5Normalisation::kMinMax);
  params_.fnn5_anchor(term, 0) = m.anchor_lo();  // the parameters carry them (fnn_params.hpp)
  params_.fnn5_anchor(term, 1) = m.anchor_hi();
}

void FnnNetwork::refresh_fnn5_extrema() noexcept {
  for (int t = 0; t < fnn5_term_count(); ++t) refresh_fnn5_extrema(t);
}

Fnn5Membership FnnNetwork::fnn5_membership(int i, int j) const noexcept {
  const int row = j >= 0 && j < shape_.terms ? shape_.fnn5_row(i, j) : -1;
  if (row < 0) return {};
  Fnn5Membership term = fnn5_[static_cast<std::size_t>(row)];
  load_fnn5_term(term, row, i, j);
  return term;
}

void FnnNetwork::set_kernel(ForwardKernel kernel) {
  if (!forward_kernel_supported(kernel, shape_)) {
    throw std::invalid_argument("FnnNetwork: forward kernel " + std::string(to_string(kernel)) +
                                " is not supported for this shape on this CPU");
  }
  kernel_ = kernel;
}

int FnnNetwork::term_of_rule(int rule, int input) const noexcept {
  return (rule / stride_[static_cast<std::size_t>(input)]) % shape_.terms;
}

const Eigen::VectorXd& FnnNetwork::forward(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  const int n = shape_.inputs;
  flags_ = kForwardFlagNone;
  p_pending_ = false;
  // Layers A-B with the defined edge behaviour. The 2 x 7 kernels first try
  // the common case, in which that behaviour does nothing: both scaled inputs
  // inside the universe (false for NaN and inf).
  bool inside = false;
  if (kernel_ != ForwardKernel::kGeneric) {
    const double u0 = params_.wa(0) * x(0);
    const double u1 = params_.wa(1) * x(1);
    inside = std::abs(u0) <= kUniverse && std::abs(u1) <= kUniverse;
    if (inside) {
      x_used_(0) = x(0);
      x_used_(1) = x(1);
      u_(0) = u0;
      u_(1) = u1;
      clamped_[0] = clamped_[1] = false;
    }
  }
  for (int i = 0; i < n && !inside; ++i) {
    double xi = x(i);
    double ui = 0.0;
    const bool bad = !std::isfinite(xi);
    if (std::isnan(xi)) {
      flags_ |= kForwardFlagBadInput;
      xi = 0.0;
      ui = 0.0;
    } else if (std::isinf(xi)) {
      flags_ |= kForwardFlagBadInput;
      // Saturate toward the side the gain points to; x_used = 0 keeps wa's gradient finite.
      ui = (xi > 0) == (params_.wa(i) >= 0) ? kUniverse : -kUniverse;
      xi = 0.0;
    } else {
      ui = params_.wa(i) * xi;
    }
    const double clamped = std::clamp(ui, -kUniverse, kUniverse);
    clamped_[static_cast<std::size_t>(i)] = clamped != ui || bad;
    if (clamped != ui) flags_ |= kForwardFlagSaturated;
    x_used_(i) = xi;
    u_(i) = clamped;
  }
  // Layers C and D. The default shape (2 inputs x 7 terms, min) gets a
  // fixed-size kernel (core/forward_kernel.hpp); the AVX2 one does E and F too.
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  if (kernel_ == ForwardKernel::kAvx2Fma2x7) {
    firing_sum_ = avx2::gaussian_min_2x7(u_(0), u_(1), params_.centre.data(), params_.sigma.data(),
                                         shape_.outputs == 1 ? params_.we.data() : nullptr,
                                         kMinFiringSum, mu_.data(), d_.data(),
                                         shape_.outputs == 1 ? nullptr : p_.data(), f_.data());
    winner_takes_all_ = !(firing_sum_ >= kMinFiringSum) || !std::isfinite(firing_sum_);
    if (winner_takes_all_) {
      flags_ |= kForwardFlagNoFiring;
      fire_nearest_rule();
    }
    p_pending_ = !winner_takes_all_ && shape_.outputs == 1;  // layer F did without p
    if (winner_takes_all_ || shape_.outputs != 1) consequents();
    if (shape_.outputs == 1) {
      out_(0) = params_.wf(0) * f_(0);
    } else {
      out_ = params_.wf.cwiseProduct(f_);
    }
    return out_;
  }
#endif
  if (!fnn5_.empty()) {
    // Mixed network: the Gaussian rows as the all-Gaussian network computes
    // them (the FNN5 rows' values are overwritten below).
    if (!shape_.all_fnn5()) {
      for (int j = 0; j < shape_.terms; ++j) mu_.col(j) = u_;
      mu_.array() = (-((mu_.array() - params_.centre.array()) / params_.sigma.array()).square()).exp();
    }
    const int t = shape_.terms;
    for (int row = 0; row < static_cast<int>(fnn5_.size()); ++row) {
      const int i = fnn5_input_[static_cast<std::size_t>(row / t)];
      // Between extrema refreshes a trained term can overshoot [0, 1] a little.
      const double v = fnn5_term(row).value(u_(i));
      const double c = std::clamp(v, 0.0, 1.0);
      fnn5_clamped_[static_cast<std::size_t>(row)] = c != v ? 1 : 0;
      mu_(i, row % t) = c;
    }
    fire_rules();
  } else if (kernel_ == ForwardKernel::kFixed2x7) {
    memberships_and_rules_fixed<7>();  // ForwardKernel::kFixed2x7
  } else {
    for (int j = 0; j < shape_.terms; ++j) mu_.col(j) = u_;
    mu_.array() = (-((mu_.array() - params_.centre.array()) / params_.sigma.array()).square()).exp();
    fire_rules();
  }
  // Layer E, with the winner-takes-all fallback when nothing fires.
  firing_sum_ = d_.sum();
  winner_takes_all_ = !(firing_sum_ >= kMinFiringSum) || !std::isfinite(firing_sum_);
  if (winner_takes_all_) {
    flags_ |= kForwardFlagNoFiring;
    fire_nearest_rule();
  } else {
    p_ = d_ * (1.0 / firing_sum_);
  }
  // Layers F-G.
  consequents();
  out_ = params_.wf.cwiseProduct(f_);
  return out_;
}

void FnnNetwork::materialize_normalized_firing() const noexcept {
  p_ = d_ * (1.0 / firing_sum_);  // as layer E of forward() rounds it
  p_pending_ = false;
}

void FnnNetwork::consequents() noexcept {
  if (shape_.outputs == 1) {
    f_(0) = Eigen::Map<const Eigen::VectorXd>(params_.we.data(), rules_).dot(p_);
  } else {
    f_.noalias() = params_.we * p_;
  }
}

template <int kTerms>
void FnnNetwork::memberships_and_rules_fixed() noexcept {
  using Block = Eigen::Array<double, 2, kTerms>;
  Block u;
  u.row(0).setConstant(u_(0));
  u.row(1).setConstant(u_(1));
  const Eigen::Map<const Block> c(params_.centre.data());
  const Eigen::Map<const Block> s(params_.sigma.data());
  Eigen::Map<Block> mu(mu_.data());
  mu = (-((u - c) / s).square()).exp();
  // Rule (a, b) fires min(mu_0a, mu_1b); the arg-min is recovered in backward().
  using Column = Eigen::Array<double, kTerms, 1>;
  const Column second = mu.row(1).transpose();
  for (int a = 0; a < kTerms; ++a) {
    Eigen::Map<Column>(d_.data() + a * kTerms) = second.min(mu(0, a));
  }
}

void FnnNetwork::fire_rules() noexcept {
  const int n = shape_.inputs;
  const int t = shape_.terms;
  std::array<int, kMaxInputs> idx{};
  for (int l = 0; l < rules_; ++l) {
    if (shape_.tnorm == TNorm::kMin) {
      double best = mu_(0, idx[0]);
      for (int i = 1; i < n; ++i) best = std::min(best, mu_(i, idx[static_cast<std::size_t>(i)]));
      d_(l) = best;
    } else {
      double prod = 1.0;
      for (int i = 0; i < n; ++i) prod *= mu_(i, idx[static_cast<std::size_t>(i)]);
      d_(l) = prod;
    }
    // Mixed-radix increment, last input fastest.
    for (int i = n - 1; i >= 0; --i) {
      if (++idx[static_cast<std::size_t>(i)] < t) break;
      idx[static_cast<std::size_t>(i)] = 0;
    }
  }
}

void FnnNetwork::fire_nearest_rule() noexcept {
  int rule = 0;
  for (int i = 0; i < shape_.inputs; ++i) {
    int best = 0;
    double best_dist = std::numeric_limits<double>::infinity();
    for (int j = 0; j < shape_.terms; ++j) {
      const double dist = std::abs(u_(i) - params_.centre(i, j));
      if (dist < best_dist) {
        best_dist = dist;
        best = j;
      }
    }
    rule += best * stride_[static_cast<std::size_t>(i)];
  }
  p_.setZero();
  p_(rule) = 1.0;
}

void FnnNetwork::backward(const Eigen::Ref<const Eigen::VectorXd>& dj_do,
                          FnnParams& grad) noexcept {
  if (p_pending_) materialize_normalized_firing();
  const int n = shape_.inputs;
  const int t = shape_.terms;
  // Layers G and F.
  grad.wf = dj_do.cwiseProduct(f_);
  gf_ = dj_do.cwiseProduct(params_.wf);
  grad.we.noalias() = gf_ * p_.transpose();
  grad.wa.setZero();
  grad.centre.setZero();
  grad.sigma.setZero();
  grad.w23.setZero();
  if (winner_takes_all_) return;  // p does not depend on the antecedents here

  // Layer E (corrected eq. 14): dJ/dd_l = (dJ/dp_l - sum_j dJ/dp_j p_j) / sum(d).
  const bool fixed_2x7 = kernel_ != ForwardKernel::kGeneric;  // 2 x 7 Gaussian terms, min
  if (fixed_2x7 && shape_.outputs == 1) {
    dp_ = Eigen::Map<const Eigen::VectorXd>(params_.we.data(), rules_) * gf_(0);  // the gemv's products
  } else {
    dp_.noalias() = params_.we.transpose() * gf_;
  }
  const double mean_dp = dp_.dot(p_);
  // Layer D: route each rule's derivative to the memberships that set it.
  dmu_.setZero();
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  if (kernel_ == ForwardKernel::kAvx2Fma2x7) {
    avx2::route_min_2x7(mu_.data(), dp_.data(), mean_dp, firing_sum_, dmu_.data());
  } else if (fixed_2x7) {
    route_min_2x7(mean_dp);
  }
#else
  if (fixed_2x7) route_min_2x7(mean_dp);
#endif
  std::array<int, kMaxInputs> idx{};
  for (int l = 0; l < rules_ && !fixed_2x7; ++l) {
    const double dd = (dp_(l) - mean_dp) / firing_sum_;
    if (shape_.tnorm == TNorm::kMin) {
      // The input that set d_l; strict '<' so a tie keeps the lower input index.
      int arg = 0;
      double best = mu_(0, idx[0]);
      for (int i = 1; i < n; ++i) {
        const double v = mu_(i, idx[static_cast<std::size_t>(i)]);
        if (v < best) {
          best = v;
          arg = i;
        }
      }
      dmu_(arg, idx[static_cast<std::size_t>(arg)]) += dd;
    } else {
      for (int i = 0; i < n; ++i) {
        double others = 1.0;
        for (int k = 0; k < n; ++k) {
          if (k != i) others *= mu_(k, idx[static_cast<std::size_t>(k)]);
        }
        dmu_(i, idx[static_cast<std::size_t>(i)]) += dd * others;
      }
    }
    for (int i = n - 1; i >= 0; --i) {
      if (++idx[static_cast<std::size_t>(i)] < t) break;
      idx[static_cast<std::size_t>(i)] = 0;
    }
  }
  // Layers C and B, each input by its own membership family.
  int fnn5_rank = 0;
  for (int i = 0; i < n; ++i) {
    double dj_du = 0.0;
    if (shape_.membership_of(i) == MembershipKind::kFnn5) {
      Fnn5Gradient g;
      const int first_row = (fnn5_rank++) * t;
      for (int j = 0; j < t; ++j) {
        const int row = first_row + j;
        if (fnn5_clamped_[static_cast<std::size_t>(row)] != 0) continue;  // flat there
        const Fnn5Membership& term = fnn5_term(row);
        term.gradient(u_(i), g);
        const double dm = dmu_(i, j);
        grad.centre(i, j) = dm * g.d_centre;
        grad.sigma(i, j) = dm * g.d_sigma;
        for (int k = 0; k < kFnn5Components; ++k) {
          grad.w23(row, k) = dm * g.d_weights[static_cast<std::size_t>(k)];
        }
        dj_du += dm * term.derivative(u_(i));
      }
      grad.wa(i) = clamped_[static_cast<std::size_t>(i)] ? 0.0 : dj_du * x_used_(i);
      continue;
    }
    for (int j = 0; j < t; ++j) {
      const double s = params_.sigma(i, j);
      const double r = u_(i) - params_.centre(i, j);
      const double g = dmu_(i, j) * mu_(i, j);  // dJ/dI^c, I^c = -(r/s)^2
      grad.centre(i, j) = g * 2.0 * r / (s * s);
      grad.sigma(i, j) = g * 2.0 * r * r / (s * s * s);
      dj_du -= g * 2.0 * r / (s * s);
    }
    grad.wa(i) = clamped_[static_cast<std::size_t>(i)] ? 0.0 : dj_du * x_used_(i);
  }
}

void FnnNetwork::route_min_2x7(double mean_dp) noexcept {
  // The generic loop's arithmetic in its order, without its index bookkeeping
  // and branches: rule 7a + b's arg-min is input 1 iff mu(1, b) < mu(0, a).
  for (int a = 0; a < 7; ++a) {
    const double first = mu_(0, a);
    double to_first = dmu_(0, a);
    for (int b = 0; b < 7; ++b) {
      const double dd = (dp_(7 * a + b) - mean_dp) / firing_sum_;
      const bool second = mu_(1, b) < first;
      to_first += second ? 0.0 : dd;  // + 0.0 leaves every sum that starts at +0 unchanged
      dmu_(1, b) += second ? dd : 0.0;
    }
    dmu_(0, a) = to_first;
  }
}

Fnn5Membership& FnnNetwork::fnn5_term(int row) noexcept {
  const int i = fnn5_input_[static_cast<std::size_t>(row / shape_.terms)];
  const int j = row % shape_.terms;
  Fnn5Membership& term = fnn5_[static_cast<std::size_t>(row)];
  load_fnn5_term(term, row, i, j);
  return term;
}

void FnnNetwork::load_fnn5_term(Fnn5Membership& term, int row, int i, int j) const noexcept {
  term.set_centre(params_.centre(i, j));
  term.set_sigma(params_.sigma(i, j));
  term.set_anchors(params_.fnn5_anchor(row, 0), params_.fnn5_anchor(row, 1));
  auto w = term.weights();
  for (int k = 0; k < kFnn5Components; ++k) {
    w[static_cast<std::size_t>(k)] = params_.w23(row, k);
  }
}

}  // namespace cncfnn::core
