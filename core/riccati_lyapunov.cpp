#include "core/riccati_lyapunov.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cncfnn::core {
namespace {

// Relative residual a solution must reach; far above round-off for the small,
// well-scaled systems of this project, far below anything that would matter.
constexpr double kMaxRelativeResidual = 1e-8;

void require_square(const Eigen::MatrixXd& m, const char* what, Eigen::Index n) {
  if (m.rows() != n || m.cols() != n) {
    throw std::invalid_argument(std::string(what) + " must be " + std::to_string(n) + "x" +
                                std::to_string(n) + ", got " + std::to_string(m.rows()) + "x" +
                                std::to_string(m.cols()));
  }
  if (!m.allFinite()) {
    throw std::invalid_argument(std::string(what) + " contains NaN or inf");
  }
}

Eigen::MatrixXd kronecker(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  Eigen::MatrixXd k(x.rows() * y.rows(), x.cols() * y.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      k.block(i * y.rows(), j * y.cols(), y.rows(), y.cols()) = x(i, j) * y;
    }
  }
  return k;
}

double scale_of(const Eigen::MatrixXd& a, const Eigen::MatrixXd& x, const Eigen::MatrixXd& q) {
  return 1.0 + q.norm() + 2.0 * a.norm() * x.norm();
}

}  // namespace

Eigen::MatrixXd error_dynamics_matrix(const Eigen::VectorXd& alpha) {
  const Eigen::Index r = alpha.size();
  if (r < 1) {
    throw std::invalid_argument("alpha must have at least one element (relative degree >= 1)");
  }
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(r, r);
  for (Eigen::Index k = 0; k + 1 < r; ++k) {
    a(k, k + 1) = 1.0;
  }
  a.row(r - 1) = -alpha.transpose();
  return a;
}

double lyapunov_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& x,
                         const Eigen::MatrixXd& q) {
  return (a.transpose() * x + x * a + q).norm();
}

double riccati_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& s,
                        const Eigen::MatrixXd& q, const Eigen::MatrixXd& x) {
  return (a.transpose() * x + x * a + x * s * x + q).norm();
}

Eigen::MatrixXd solve_continuous_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q) {
  const Eigen::Index n = a.rows();
  require_square(a, "Lyapunov: A", n);
  require_square(q, "Lyapunov: Q", n);
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd k = kronecker(eye, a.transpose()) + kronecker(a.transpose(), eye);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
  if (!lu.isInvertible()) {
    throw std::runtime_error(
        "Lyapunov: A^T X + X A + Q = 0 is singular (A has eigenvalues with lambda_i + lambda_j = 0)");
  }
  const Eigen::VectorXd vec_q = Eigen::Map<const Eigen::VectorXd>(q.data(), n * n);
  const Eigen::VectorXd vec_x = lu.solve(-vec_q);
  Eigen::MatrixXd x = Eigen::Map<const Eigen::MatrixXd>(vec_x.data(), n, n);
  x = 0.5 * (x + x.transpose()).eval();
  const double residual = lyapunov_residual(a, x, q);
  if (!x.allFinite() || residual > kMaxRelativeResidual * scale_of(a, x, q)) {
    throw std::runtime_error("Lyapunov: residual " + std::to_string(residual) + " is not small");
  }
  return x;
}

Eigen::MatrixXd solve_continuous_riccati(const Eigen::MatrixXd& a, const Eigen::MatrixXd& s,
                                         const Eigen::MatrixXd& q) {
  const Eigen::Index n = a.rows();
  require_square(a, "Riccati: A", n);
  require_square(s, "Riccati: S", n);
  require_square(q, "Riccati: Q", n);
  Eigen::MatrixXd h(2 * n, 2 * n);
  h << a, s, -q, -a.transpose();

  const Eigen::EigenSolver<Eigen::MatrixXd> es(h, true);
  if (es.info() != Eigen::Success) {
    throw std::runtime_error("Riccati: eigen-decomposition of the Hamiltonian failed");
  }
  // Eigenvalues of a Hamiltonian come in pairs (lambda, -lambda); the
  // stabilising solution needs none on the imaginary axis.
  const double axis_tol = 1e-9 * (1.0 + h.norm());
  Eigen::MatrixXcd u(2 * n, n);
  Eigen::Index stable = 0;
  for (Eigen::Index k = 0; k < 2 * n; ++k) {
    const double re = es.eigenvalues()(k).real();
    if (std::abs(re) <= axis_tol) {
      throw std::runtime_error(
          "Riccati: the Hamiltonian has eigenvalues on the imaginary axis, no stabilising "
          "solution exists (for the H-infinity form P b b^T P / rho^2: rho is too small for "
          "this A and Q)");
    }
    if (re < 0.0 && stable < n) {
      u.col(stable++) = es.eigenvectors().col(k);
    }
  }
  if (stable != n) {
    throw std::runtime_error("Riccati: the Hamiltonian does not have n stable eigenvalues");
  }
  const Eigen::MatrixXcd u1 = u.topRows(n);
  const Eigen::MatrixXcd u2 = u.bottomRows(n);
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(u1);
  if (!lu.isInvertible()) {
    throw std::runtime_error(
        "Riccati: the stable subspace is not a graph [I; X] (U1 singular), no stabilising "
        "solution exists");
  }
  const Eigen::MatrixXcd xc = u2 * lu.inverse();
  if (xc.imag().norm() > 1e-6 * (1.0 + xc.real().norm())) {
    throw std::runtime_error("Riccati: solution has a significant imaginary part");
  }
  Eigen::MatrixXd x = xc.real();
  x = 0.5 * (x + x.transpose()).eval();
  const double residual = riccati_residual(a, s, q, x);
  if (!x.allFinite() || residual > kMaxRelativeResidual * (scale_of(a, x, q) + x.norm() * s.norm() * x.norm())) {
    throw std::runtime_error("Riccati: residual " + std::to_string(residual) + " is not small");
  }
  return x;
}

}  // namespace cncfnn::core
