// Compiled with -mavx2 -mfma -ffp-contract=off (core/CMakeLists.txt):
// intrinsics only, no Eigen, no standard-library templates (ODR).
//
// Both loops walk each column j of the lower triangle in blocks of four rows
// that start at a multiple of four (i0 = j & ~3), so that the stores into y
// of one column and the loads of the next hit the same aligned-to-the-grid
// addresses (store forwarding works); rows above the diagonal in the first
// block are masked out by selection, never by multiplication, so whatever the
// upper triangle holds cannot leak in, and are stored back bit for bit.
// Masked stores (slow) only where a block runs past row n.
#include "core/rls_avx2.hpp"

#include <immintrin.h>

namespace cncfnn::core::avx2 {
namespace {

// Lane k of the result is all ones when first + k >= from (and < to).
inline __m256i lanes_in(int first, int from, int to) {
  const __m256i idx = _mm256_add_epi64(_mm256_set1_epi64x(first), _mm256_setr_epi64x(0, 1, 2, 3));
  const __m256i ge = _mm256_cmpgt_epi64(idx, _mm256_set1_epi64x(static_cast<long long>(from) - 1));
  const __m256i lt = _mm256_cmpgt_epi64(_mm256_set1_epi64x(to), idx);
  return _mm256_and_si256(ge, lt);
}

// kFrom[k]: lanes >= k of a block (k = 0..4), so no mask is computed per column.
alignas(32) constexpr long long kFrom[5][4] = {
    {-1, -1, -1, -1}, {0, -1, -1, -1}, {0, 0, -1, -1}, {0, 0, 0, -1}, {0, 0, 0, 0}};

inline __m256i lanes_from(int k) {
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(kFrom[k]));
}

inline __m256d select(__m256i mask, __m256d v) {
  return _mm256_and_pd(_mm256_castsi256_pd(mask), v);  // bitwise: no arithmetic on unselected lanes
}

inline double horizontal_sum(__m256d v) {
  __m128d lo = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(lo, _mm_unpackhi_pd(lo, lo)));
}

}  // namespace

void symmetric_lower_times(const double* q, int n, const double* x, double* y, double* work) noexcept {
  const int full_end = n & ~3;  // blocks [i, i + 4) with i + 4 <= n
  const int padded = (n + 3) & ~3;
  const __m256i tail = lanes_in(full_end, full_end, n);
  // y is accumulated in work[0, padded) with full-width stores only: a masked
  // store followed by the next column's load of the same block cannot be
  // forwarded and would serialise all n columns on the last block.
  double* acc = work;
  double* dots = work + padded;  // sum_{i > j} q_ij x_i, kept apart for the same reason
  for (int i = 0; i < padded; ++i) acc[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* col = q + static_cast<long>(j) * n;
    const __m256d xj = _mm256_set1_pd(x[j]);
    __m256d dot = _mm256_setzero_pd();
    int i = j & ~3;
    const __m256i lower_in = lanes_from(j - i);
    const __m256i strict_in = lanes_from(j - i + 1);
    // Rows above j (and past n) take part as exact zeros.
    if (i + 4 <= n) {
      const __m256d c = _mm256_loadu_pd(col + i);
      _mm256_storeu_pd(acc + i, _mm256_fmadd_pd(select(lower_in, c), xj, _mm256_loadu_pd(acc + i)));
      dot = _mm256_fmadd_pd(select(strict_in, c), _mm256_loadu_pd(x + i), dot);
    } else {  // the first block is also the last
      const __m256d c = _mm256_maskload_pd(col + i, _mm256_and_si256(lower_in, tail));
      _mm256_storeu_pd(acc + i, _mm256_fmadd_pd(c, xj, _mm256_loadu_pd(acc + i)));
      dot = _mm256_fmadd_pd(select(strict_in, c), _mm256_maskload_pd(x + i, tail), dot);
    }
    for (i += 4; i < full_end; i += 4) {
      const __m256d c = _mm256_loadu_pd(col + i);
      _mm256_storeu_pd(acc + i, _mm256_fmadd_pd(c, xj, _mm256_loadu_pd(acc + i)));
      dot = _mm256_fmadd_pd(c, _mm256_loadu_pd(x + i), dot);
    }
    if (i < n) {
      const __m256d c = _mm256_maskload_pd(col + i, tail);
      _mm256_storeu_pd(acc + i, _mm256_fmadd_pd(c, xj, _mm256_loadu_pd(acc + i)));
      dot = _mm256_fmadd_pd(c, _mm256_maskload_pd(x + i, tail), dot);
    }
    dots[j] = horizontal_sum(dot);
  }
  for (int k = 0; k < n; ++k) y[k] = acc[k] + dots[k];
}

void lower_rank_one_scaled(double* q, int n, const double* v, double alpha, double scale) noexcept {
  const int full_end = n & ~3;
  const __m256i tail = lanes_in(full_end, full_end, n);
  const __m256d s = _mm256_set1_pd(scale);
  for (int j = 0; j < n; ++j) {
    double* col = q + static_cast<long>(j) * n;
    const __m256d a = _mm256_set1_pd(alpha * v[j]);
    int i = j & ~3;
    if (i + 4 <= n) {
      // Full-width store; rows above j get their old value back.
      const __m256d c = _mm256_loadu_pd(col + i);
      const __m256d updated = _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_loadu_pd(v + i))), s);
      _mm256_storeu_pd(col + i, _mm256_blendv_pd(c, updated, _mm256_castsi256_pd(lanes_from(j - i))));
      i += 4;
    } else {
      const __m256i in = _mm256_and_si256(lanes_from(j - i), tail);
      const __m256d c = _mm256_maskload_pd(col + i, in);
      const __m256d updated = _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_maskload_pd(v + i, in))), s);
      _mm256_maskstore_pd(col + i, in, updated);
      i += 4;
    }
    for (; i < full_end; i += 4) {
      const __m256d c = _mm256_loadu_pd(col + i);
      _mm256_storeu_pd(col + i, _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_loadu_pd(v + i))), s));
    }
    if (i < n) {
      const __m256d c = _mm256_maskload_pd(col + i, tail);
      _mm256_maskstore_pd(col + i, tail,
                          _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_maskload_pd(v + i, tail))), s));
    }
  }
}

}  // namespace cncfnn::core::avx2
