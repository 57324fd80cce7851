#pragma once
// Dense solvers for the two matrix equations of Lin, Tsai and Liu (2001):
// the Lyapunov equation of the robust law and the Riccati-like equation (25)
// of the gradient law. Start-up code: they allocate and throw on bad input.

#include <Eigen/Dense>

namespace cncfnn::core {

/// Solves A^T X + X A + Q = 0 for X through the Kronecker-product linear
/// system (I (x) A^T + A^T (x) I) vec X = -vec Q. Meant for small n (n^2 x n^2
/// system). Throws std::invalid_argument on non-square, mismatched or
/// non-finite input and std::runtime_error if the equation is singular
/// (lambda_i(A) + lambda_j(A) = 0 for some i, j) or the residual is not small.
[[nodiscard]] Eigen::MatrixXd solve_continuous_lyapunov(const Eigen::MatrixXd& a,
                                                        const Eigen::MatrixXd& q);

/// Stabilising solution of A^T X + X A + X S X + Q = 0 (S symmetric of either
/// sign, so the H-infinity form X b b^T X / rho^2 is included) from the stable
/// invariant subspace of the Hamiltonian [[A, S], [-Q, -A^T]]. "Stabilising":
/// A + S X is Hurwitz. Throws std::runtime_error naming the reason when no
/// such solution exists (Hamiltonian eigenvalues on the imaginary axis, a
/// singular subspace basis, or a residual that is not small).
[[nodiscard]] Eigen::MatrixXd solve_continuous_riccati(const Eigen::MatrixXd& a,
                                                       const Eigen::MatrixXd& s,
                                                       const Eigen::MatrixXd& q);

/// Frobenius norm of A^T X + X A + Q.
[[nodiscard]] double lyapunov_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& x,
                                       const Eigen::MatrixXd& q);

/// Frobenius norm of A^T X + X A + X S X + Q.
[[nodiscard]] double riccati_residual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& s,
                                      const Eigen::MatrixXd& q, const Eigen::MatrixXd& x);

/// Companion matrix of the error dynamics (eq. 22): ones on the
/// super-diagonal, last row -alpha^T. alpha has the relative degree's length.
[[nodiscard]] Eigen::MatrixXd error_dynamics_matrix(const Eigen::VectorXd& alpha);

}  // namespace cncfnn::core
