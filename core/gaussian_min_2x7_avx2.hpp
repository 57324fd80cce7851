#pragma once
// AVX2+FMA kernel for layers C-F of the default Zhou network (2 inputs x 7
// Gaussian terms, min t-norm) and the exp it is built on. The definitions live
// in core/gaussian_min_2x7_avx2.cpp, the one translation unit compiled with
// -mavx2 -mfma; call them only when cpu_has_avx2_fma() (core/forward_kernel.hpp)
// is true. Plain declarations only: nothing inline or templated is shared with
// that translation unit, so no AVX code can leak into baseline code (ODR).
// Built on x86-64 only (CNCFNN_HAVE_AVX2_KERNEL).

namespace cncfnn::core::avx2 {

/// y_k = e^(x_k) for x_k <= 0 (also -inf -> 0 and NaN -> NaN), within 1 ulp
/// of std::exp, gradual underflow included (tests/core/fast_exp_test.cpp).
void exp_nonpositive(const double* x, double* y, int count) noexcept;

/// Layers C and D, and E and F when the firing sum is usable:
///   mu(i, j) = exp(-((u_i - centre(i, j)) / sigma(i, j))^2)   (2 x 7, column-major)
///   d(7 a + b) = min(mu(0, a), mu(1, b))
/// Returns sum(d). If that sum is finite and >= min_firing_sum it also writes,
/// unless `p` is null, p = d * (1 / sum) and, if `we0` is not null,
/// *f0 = sum_l we0[l] d_l * (1 / sum) (we0: the 49 consequents of a single
/// output); otherwise p and f0 are left alone for the caller's winner-takes-all.
double gaussian_min_2x7(double u0, double u1, const double* centre, const double* sigma,
                        const double* we0, double min_firing_sum, double* mu, double* d, double* p,
                        double* f0) noexcept;

/// Backward through layers E and D of the same network: dd_l = (dp_l - mean_dp)
/// / firing_sum goes to the membership that set rule l's minimum (input 1's
/// term b iff mu(1, b) < mu(0, a), so a tie keeps input 0). Writes all 14 of
/// dmu (2 x 7, column-major), with the generic path's roundings and order of
/// summation, so the result is the same to the bit.
void route_min_2x7(const double* mu, const double* dp, double mean_dp, double firing_sum,
                   double* dmu) noexcept;

}  // namespace cncfnn::core::avx2
