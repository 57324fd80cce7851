#include "core/recursive_least_squares.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

#include "core/forward_kernel.hpp"
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
#include "core/rls_avx2.hpp"
#endif

namespace cncfnn::core {

RecursiveLeastSquares::RecursiveLeastSquares(int size, double initial_covariance)
    : q0_(initial_covariance) {
  if (size < 1) throw std::invalid_argument("RecursiveLeastSquares: size must be at least 1");
  if (!(initial_covariance > 0.0) || !std::isfinite(initial_covariance)) {
    throw std::invalid_argument("RecursiveLeastSquares: initial covariance must be finite and > 0");
  }
  q_ = Eigen::MatrixXd::Identity(size, size) * q0_;
  qphi_ = Eigen::VectorXd::Zero(size);
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  work_ = Eigen::VectorXd::Zero(avx2::rls_work_size(size));
#endif
  use_avx2_ = cpu_has_avx2_fma();
}

void RecursiveLeastSquares::set_use_avx2(bool on) {
  if (on && !cpu_has_avx2_fma()) {
    throw std::invalid_argument("RecursiveLeastSquares: AVX2+FMA requested but this CPU lacks them");
  }
  use_avx2_ = on;
}

void RecursiveLeastSquares::reset() noexcept {
  q_.setIdentity();
  q_ *= q0_;
}

void RecursiveLeastSquares::set_covariance(const Eigen::MatrixXd& q) {
  if (q.rows() != q_.rows() || q.cols() != q_.cols()) {
    throw std::invalid_argument("RecursiveLeastSquares: covariance is " + std::to_string(q.rows()) +
                                "x" + std::to_string(q.cols()) + ", expected " +
                                std::to_string(q_.rows()) + "x" + std::to_string(q_.cols()));
  }
  if (!q.allFinite()) throw std::invalid_argument("RecursiveLeastSquares: covariance not finite");
  if (!q.isApprox(q.transpose(), 1e-9)) {
    throw std::invalid_argument("RecursiveLeastSquares: covariance not symmetric");
  }
  q_ = q;
}

bool RecursiveLeastSquares::assign_covariance(const Eigen::MatrixXd& q) noexcept {
  if (q.rows() != q_.rows() || q.cols() != q_.cols()) return false;
  q_ = q;  // equal sizes: Eigen copies into the existing storage
  return true;
}

void RecursiveLeastSquares::copy_covariance(Eigen::MatrixXd& out) const noexcept {
  out.triangularView<Eigen::Lower>() = q_;
  out.triangularView<Eigen::StrictlyUpper>() = q_.transpose();
}

Eigen::MatrixXd RecursiveLeastSquares::covariance() const {
  return q_.selfadjointView<Eigen::Lower>();
}

std::uint32_t RecursiveLeastSquares::update(const Eigen::Ref<const Eigen::VectorXd>& phi,
                                            double error, double forgetting, double max_trace,
                                            Eigen::Ref<Eigen::VectorXd> delta) noexcept {
  delta.setZero();
  if (phi.squaredNorm() == 0.0) return kRlsFlagSkipped;
  // Only the lower triangle of Q is kept up to date: Q is symmetric, and
  // updating half of it halves the cost of the rank-one step.
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  if (use_avx2_) {
    avx2::symmetric_lower_times(q_.data(), size(), phi.data(), qphi_.data(), work_.data());
  } else {
    qphi_.noalias() = q_.selfadjointView<Eigen::Lower>() * phi;
  }
#else
  qphi_.noalias() = q_.selfadjointView<Eigen::Lower>() * phi;
#endif
  const double denom = forgetting + phi.dot(qphi_);
  if (!(denom > 0.0) || !std::isfinite(denom) || !std::isfinite(error)) {
    reset();
    return kRlsFlagReset;
  }
  std::uint32_t flags = kRlsFlagNone;
  delta = qphi_ * (error / denom);
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  if (use_avx2_) {
    // One pass instead of two: the wind-up guard needs trace(Q - g phi' Q),
    // which is the diagonal of the update, summed in the order Eigen's trace() uses.
    const double alpha = -1.0 / denom;
    double scale = 1.0;
    if (forgetting < 1.0) {
      double trace = 0.0;
      for (int j = 0; j < size(); ++j) trace += q_(j, j) + (alpha * qphi_(j)) * qphi_(j);
      if (trace / forgetting <= max_trace) {
        scale = 1.0 / forgetting;
      } else {
        flags |= kRlsFlagForgettingSuspended;
      }
    }
    avx2::lower_rank_one_scaled(q_.data(), size(), qphi_.data(), alpha, scale);
    return flags;
  }
#endif
  // Q - Q phi phi' Q / denom, with Q symmetric so phi' Q = (Q phi)'.
  q_.selfadjointView<Eigen::Lower>().rankUpdate(qphi_, -1.0 / denom);
  if (forgetting < 1.0) {
    if (q_.trace() / forgetting <= max_trace) {
      q_.triangularView<Eigen::Lower>() *= 1.0 / forgetting;
    } else {
      flags |= kRlsFlagForgettingSuspended;
    }
  }
  return flags;
}

}  // namespace cncfnn::core
