#pragma once
// Exponentially weighted recursive least squares for one linear-in-parameters
// output y = phi' theta. This is the "similar Newton" (SN) phase of Zhou et al.,
// eqs. (35)-(38), written the way the matrix inversion lemma actually gives it
// (NOTES.md item 6):
//   g = Q phi / (lambda + phi' Q phi)       gain
//   theta += g e                             e = y - phi' theta
//   Q = (Q - g phi' Q) / lambda
// Eq. (36) as printed drops the "lambda +" in the denominator; then Q phi = 0
// after every step, Q loses one rank per step and learning stops after S steps
// (tests/core/recursive_least_squares_test.cpp shows it).
//
// Wind-up guard: with lambda < 1 and a regressor that barely changes (steady
// cutting), Q grows like lambda^-k in the unexcited directions. Forgetting is
// therefore suspended (lambda = 1 for that step) whenever trace(Q) would exceed
// max_trace, so Q stays bounded by max_trace plus the data term.

#include <cstdint>

#include <Eigen/Core>

namespace cncfnn::core {

enum RlsFlag : std::uint32_t {
  kRlsFlagNone = 0,
  kRlsFlagForgettingSuspended = 1u << 0,  ///< the wind-up guard held lambda at 1
  kRlsFlagReset = 1u << 1,                ///< non-finite or non-positive denominator: Q reset
  kRlsFlagSkipped = 1u << 2,              ///< zero regressor: nothing to learn
};

class RecursiveLeastSquares {
 public:
  /// Q_0 = initial_covariance * I.
  RecursiveLeastSquares(int size, double initial_covariance);

  [[nodiscard]] int size() const noexcept { return static_cast<int>(q_.rows()); }
  void reset() noexcept;

  /// One step: writes theta's correction into `delta` (size n) and updates Q.
  /// Returns RlsFlag bits. No allocation.
  std::uint32_t update(const Eigen::Ref<const Eigen::VectorXd>& phi, double error,
                       double forgetting, double max_trace,
                       Eigen::Ref<Eigen::VectorXd> delta) noexcept;

  /// The full symmetric covariance (allocates: for saving and tests).
  [[nodiscard]] Eigen::MatrixXd covariance() const;
  /// Writes the full symmetric covariance into `out`, which must already be
  /// size x size (then nothing allocates: usable on the real-time path).
  void copy_covariance(Eigen::MatrixXd& out) const noexcept;
  /// Trace of the covariance, without allocating.
  /// For loading a saved state. Throws std::invalid_argument on a size mismatch
  /// or a non-finite / asymmetric matrix.
  void set_covariance(const Eigen::MatrixXd& q);
  /// The real-time path's load (a tool change): copies `q`, already checked
  /// as set_covariance() would (finite, symmetric), without allocating.
  /// False, nothing changed, on a size mismatch (the one check it can afford).
  bool assign_covariance(const Eigen::MatrixXd& q) noexcept;
  [[nodiscard]] double initial_covariance() const noexcept { return q0_; }

  /// True if update() runs the AVX2+FMA loops (core/rls_avx2.hpp); chosen at
  /// construction when the CPU has them. Both give the same estimates to rounding.
  [[nodiscard]] bool uses_avx2() const noexcept { return use_avx2_; }
  /// Selects Eigen's loops (false) or the AVX2 ones (tests, benchmarks).
  /// Throws std::invalid_argument when asking for AVX2 on a CPU without it.
  void set_use_avx2(bool on);

 private:
  double q0_;
  Eigen::MatrixXd q_;  // only the lower triangle is maintained
  Eigen::VectorXd qphi_;
  Eigen::VectorXd work_;  // scratch for the AVX2 product
  bool use_avx2_ = false;
};

}  // namespace cncfnn::core
