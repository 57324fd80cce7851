#pragma once
// AVX2+FMA loops for RecursiveLeastSquares on the lower triangle of a
// column-major n x n covariance (leading dimension n). Defined in
// core/rls_avx2.cpp, compiled with -mavx2 -mfma; call only when
// cpu_has_avx2_fma() (core/forward_kernel.hpp). Declarations only (ODR: see
// core/gaussian_min_2x7_avx2.hpp). Entries above the diagonal are never read
// as numbers (they may hold anything) and only ever written back unchanged.

namespace cncfnn::core::avx2 {

/// Scratch doubles symmetric_lower_times() needs for size n.
constexpr int rls_work_size(int n) noexcept { return 2 * ((n + 3) & ~3); }

/// y = Q x with Q symmetric, read from its lower triangle. `work` holds
/// rls_work_size(n) doubles.
void symmetric_lower_times(const double* q, int n, const double* x, double* y, double* work) noexcept;

/// Lower triangle of Q <- (Q + (alpha v_j) v_i) * scale, rounded like Eigen's
/// rankUpdate followed by a separate scaling (no fused multiply-add).
void lower_rank_one_scaled(double* q, int n, const double* v, double alpha, double scale) noexcept;

}  // namespace cncfnn::core::avx2
