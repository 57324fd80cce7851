// Compiled with -mavx2 -mfma (core/CMakeLists.txt). Intrinsics and plain code
// only: no Eigen, no standard-library templates, so that no inline function
// instantiated here with AVX instructions can be picked by the linker for
// baseline code (ODR). Everything but the two exported functions is in an
// anonymous namespace.
#include "core/gaussian_min_2x7_avx2.hpp"

#include <immintrin.h>

namespace cncfnn::core::avx2 {
namespace {

constexpr double kLog2e = 1.4426950408889634073599;
// Cody-Waite split of ln 2: kLn2Hi has 11+ trailing zero bits, so n kLn2Hi is
// exact for |n| < 2048 and x - n kLn2Hi is exact (Sterbenz).
constexpr double kLn2Hi = 0.693145751953125;
constexpr double kLn2Lo = 1.42860682030941723212e-6;
// e^-746 is below half the least subnormal (2^-1075 = e^-745.13...): rounds to 0.
constexpr double kExpArgMin = -746.0;
// Adding this to an integer-valued double |v| < 2^51 leaves v + 1023 in the
// low mantissa bits; shifted left by 52 they are the exponent field of 2^v.
constexpr double kExponentShift = 6755399441055744.0 + 1023.0;  // 0x1.8p52 + bias
// 2^n is built in two factors, 2^max(n, -1020) 2^(rest), so that subnormal
// results are rounded once, in the last multiplication.
constexpr double kFirstScaleMin = -1020.0;
constexpr double kMaxFinite = 1.7976931348623157e308;

// 1/k!, k = 2..13 (k = 0, 1 are the explicit 1 + r): the Taylor remainder on |r| <= ln2/2 is r^14/14! < 5e-18.
constexpr double kC2 = 0.5, kC3 = 0.16666666666666666;
constexpr double kC4 = 0.041666666666666664, kC5 = 0.008333333333333333;
constexpr double kC6 = 0.001388888888888889, kC7 = 0.0001984126984126984;
constexpr double kC8 = 2.48015873015873e-05, kC9 = 2.7557319223985893e-06;
constexpr double kC10 = 2.755731922398589e-07, kC11 = 2.505210838544172e-08;
constexpr double kC12 = 2.08767569878681e-09, kC13 = 1.6059043836821613e-10;

inline __m256d splat(double v) { return _mm256_set1_pd(v); }

inline __m256d pow2_integer(__m256d v) {
  const __m256i bits = _mm256_castpd_si256(_mm256_add_pd(v, splat(kExponentShift)));
  return _mm256_castsi256_pd(_mm256_slli_epi64(bits, 52));
}

// e^x for x <= 0 or NaN, four lanes. Estrin's scheme: depth 4 instead of 13.
inline __m256d exp_nonpositive4(__m256d x) {
  x = _mm256_max_pd(splat(kExpArgMin), x);  // -inf -> 0 below; NaN is the 2nd operand: kept
  const __m256d n = _mm256_round_pd(_mm256_mul_pd(x, splat(kLog2e)),
                                    _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m256d r = _mm256_fnmadd_pd(n, splat(kLn2Hi), x);
  r = _mm256_fnmadd_pd(n, splat(kLn2Lo), r);
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d r4 = _mm256_mul_pd(r2, r2);
  const __m256d r8 = _mm256_mul_pd(r4, r4);
  // e^r = 1 + (r + r^2 Q(r)): the two large terms are added last, so the
  // rounding errors of Q (scaled by r^2 <= 0.12) stay below half an ulp.
  const __m256d q1 = _mm256_fmadd_pd(splat(kC3), r, splat(kC2));
  const __m256d q2 = _mm256_fmadd_pd(splat(kC5), r, splat(kC4));
  const __m256d q3 = _mm256_fmadd_pd(splat(kC7), r, splat(kC6));
  const __m256d q4 = _mm256_fmadd_pd(splat(kC9), r, splat(kC8));
  const __m256d q5 = _mm256_fmadd_pd(splat(kC11), r, splat(kC10));
  const __m256d q6 = _mm256_fmadd_pd(splat(kC13), r, splat(kC12));
  const __m256d s0 = _mm256_fmadd_pd(q2, r2, q1);
  const __m256d s1 = _mm256_fmadd_pd(q4, r2, q3);
  const __m256d s2 = _mm256_fmadd_pd(q6, r2, q5);
  const __m256d q = _mm256_fmadd_pd(s2, r8, _mm256_fmadd_pd(s1, r4, s0));
  const __m256d poly = _mm256_add_pd(splat(1.0), _mm256_fmadd_pd(r2, q, r));
  const __m256d n_first = _mm256_max_pd(splat(kFirstScaleMin), n);
  const __m256d scaled = _mm256_mul_pd(poly, pow2_integer(n_first));
  // Only results below 2^-1020 (x < -707) need the second factor: skip it
  // unless a lane does (NaN compares false and is already NaN).
  if (_mm256_movemask_pd(_mm256_cmp_pd(n, splat(kFirstScaleMin), _CMP_LT_OQ)) == 0) return scaled;
  return _mm256_mul_pd(scaled, pow2_integer(_mm256_sub_pd(n, n_first)));
}

// -((u - c) / s)^2, exactly as the generic path rounds it.
inline __m256d gaussian_arg(__m256d u, const double* c, const double* s) {
  const __m256d q = _mm256_div_pd(_mm256_sub_pd(u, _mm256_loadu_pd(c)), _mm256_loadu_pd(s));
  return _mm256_xor_pd(_mm256_mul_pd(q, q), splat(-0.0));
}

inline double horizontal_sum(__m256d v) {
  __m128d lo = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(lo, _mm_unpackhi_pd(lo, lo)));
}

}  // namespace

void exp_nonpositive(const double* x, double* y, int count) noexcept {
  int k = 0;
  for (; k + 4 <= count; k += 4) _mm256_storeu_pd(y + k, exp_nonpositive4(_mm256_loadu_pd(x + k)));
  for (; k < count; ++k) {
    alignas(32) double lane[4] = {x[k], 0.0, 0.0, 0.0};
    _mm256_store_pd(lane, exp_nonpositive4(_mm256_load_pd(lane)));
    y[k] = lane[0];
  }
}

double gaussian_min_2x7(double u0, double u1, const double* centre, const double* sigma,
                        const double* we0, double min_firing_sum, double* mu, double* d, double* p,
                        double* f0) noexcept {
  // Column-major 2 x 7: centre[2 j + i], so one register holds (u0, u1, u0, u1).
  const __m256d u = _mm256_setr_pd(u0, u1, u0, u1);
  const __m256i first_two = _mm256_setr_epi64x(-1, -1, 0, 0);
  const __m256i first_three = _mm256_setr_epi64x(-1, -1, -1, 0);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d m0 = exp_nonpositive4(gaussian_arg(u, centre, sigma));
  const __m256d m1 = exp_nonpositive4(gaussian_arg(u, centre + 4, sigma + 4));
  const __m256d m2 = exp_nonpositive4(gaussian_arg(u, centre + 8, sigma + 8));
  // Term 6 of both inputs; lanes 2-3 load nothing (c = 0, s = 1) and are zeroed.
  const __m256d c3 = _mm256_maskload_pd(centre + 12, first_two);
  const __m256d s3 = _mm256_blendv_pd(splat(1.0), _mm256_maskload_pd(sigma + 12, first_two),
                                      _mm256_castsi256_pd(first_two));
  const __m256d q3 = _mm256_div_pd(_mm256_sub_pd(u, c3), s3);
  const __m256d m3 = _mm256_blend_pd(
      exp_nonpositive4(_mm256_xor_pd(_mm256_mul_pd(q3, q3), splat(-0.0))), zero, 0xC);
  _mm256_storeu_pd(mu, m0);
  _mm256_storeu_pd(mu + 4, m1);
  _mm256_storeu_pd(mu + 8, m2);
  _mm_storeu_pd(mu + 12, _mm256_castpd256_pd128(m3));

  // Input 1's terms as a row (lane 7 is 0, so it adds nothing below).
  const __m256d row_lo = _mm256_permute4x64_pd(_mm256_unpackhi_pd(m0, m1), 0xD8);
  const __m256d row_hi = _mm256_permute4x64_pd(_mm256_unpackhi_pd(m2, m3), 0xD8);
  // Input 0's term a, broadcast: lane 0 or 2 of register a / 2.
  const __m256d first[7] = {
      _mm256_permute4x64_pd(m0, 0x00), _mm256_permute4x64_pd(m0, 0xAA),
      _mm256_permute4x64_pd(m1, 0x00), _mm256_permute4x64_pd(m1, 0xAA),
      _mm256_permute4x64_pd(m2, 0x00), _mm256_permute4x64_pd(m2, 0xAA),
      _mm256_permute4x64_pd(m3, 0x00)};

  // Layer D, its sum and the unnormalised dot product in one pass. Row a
  // covers d[7a .. 7a+7]; its 8th lane is overwritten by row a+1 (masked in
  // row 6). Sums go in a tree over the rows, not a chain: this pass is
  // latency-bound.
  __m256d row_sum[7], row_dot[7];
  for (int a = 0; a < 7; ++a) {
    const __m256d lo = _mm256_min_pd(row_lo, first[a]);
    const __m256d hi = _mm256_min_pd(row_hi, first[a]);
    _mm256_storeu_pd(d + 7 * a, lo);
    if (a < 6) {
      _mm256_storeu_pd(d + 7 * a + 4, hi);
    } else {
      _mm256_maskstore_pd(d + 7 * a + 4, first_three, hi);
    }
    row_sum[a] = _mm256_add_pd(lo, hi);
    row_dot[a] = we0 == nullptr ? zero
                                : _mm256_fmadd_pd(lo, _mm256_loadu_pd(we0 + 7 * a),
                                                  _mm256_mul_pd(hi, _mm256_maskload_pd(we0 + 7 * a + 4, first_three)));
  }
  auto tree = [](const __m256d* v) {
    return _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(v[0], v[1]), _mm256_add_pd(v[2], v[3])),
                         _mm256_add_pd(_mm256_add_pd(v[4], v[5]), v[6]));
  };
  const __m256d sum_lanes = tree(row_sum);
  const __m256d dot_lanes = tree(row_dot);
  const double sum = horizontal_sum(sum_lanes);
  if (!(sum >= min_firing_sum && sum <= kMaxFinite)) return sum;

  // Layer E: p = d * (1 / sum) as the generic path rounds it, recomputed from
  // registers rather than reloaded from the overlapping stores above.
  const double inv = 1.0 / sum;
  const __m256d scale = splat(inv);
  for (int a = 0; a < 7 && p != nullptr; ++a) {
    _mm256_storeu_pd(p + 7 * a, _mm256_mul_pd(_mm256_min_pd(row_lo, first[a]), scale));
    const __m256d hi = _mm256_mul_pd(_mm256_min_pd(row_hi, first[a]), scale);
    if (a < 6) {
      _mm256_storeu_pd(p + 7 * a + 4, hi);
    } else {
      _mm256_maskstore_pd(p + 7 * a + 4, first_three, hi);
    }
  }
  if (we0 != nullptr) *f0 = horizontal_sum(dot_lanes) * inv;
  return sum;
}

void route_min_2x7(const double* mu, const double* dp, double mean_dp, double firing_sum,
                   double* dmu) noexcept {
  const __m256i first_three = _mm256_setr_epi64x(-1, -1, -1, 0);
  const __m256d row_lo = _mm256_setr_pd(mu[1], mu[3], mu[5], mu[7]);  // mu(1, b)
  const __m256d row_hi = _mm256_setr_pd(mu[9], mu[11], mu[13], 0.0);
  const __m256d mean = splat(mean_dp);
  const __m256d sum = splat(firing_sum);
  __m256d second_lo = _mm256_setzero_pd(), second_hi = _mm256_setzero_pd();
  alignas(32) double to_first[8];
  for (int a = 0; a < 7; ++a) {
    const __m256d first = splat(mu[2 * a]);
    // Division is correctly rounded at any width: the same dd as scalar code.
    const __m256d dd_lo = _mm256_div_pd(_mm256_sub_pd(_mm256_loadu_pd(dp + 7 * a), mean), sum);
    const __m256d dd_hi = _mm256_div_pd(_mm256_sub_pd(_mm256_maskload_pd(dp + 7 * a + 4, first_three), mean), sum);
    const __m256d is_second_lo = _mm256_cmp_pd(row_lo, first, _CMP_LT_OQ);
    const __m256d is_second_hi = _mm256_cmp_pd(row_hi, first, _CMP_LT_OQ);
    // Sums over a, lane by lane in the generic loop's order (unselected terms add +0).
    second_lo = _mm256_add_pd(second_lo, _mm256_and_pd(is_second_lo, dd_lo));
    second_hi = _mm256_add_pd(second_hi, _mm256_and_pd(is_second_hi, dd_hi));
    _mm256_store_pd(to_first, _mm256_andnot_pd(is_second_lo, dd_lo));
    _mm256_store_pd(to_first + 4, _mm256_andnot_pd(is_second_hi, dd_hi));
    double s = 0.0;  // over b in order, as the generic loop adds them
    for (int b = 0; b < 7; ++b) s += to_first[b];
    dmu[2 * a] = s;
  }
  alignas(32) double second[8];
  _mm256_store_pd(second, second_lo);
  _mm256_store_pd(second + 4, second_hi);
  for (int b = 0; b < 7; ++b) dmu[2 * b + 1] = second[b];
}

}  // namespace cncfnn::core::avx2
