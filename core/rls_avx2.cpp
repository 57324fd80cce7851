// Compiled with -mavx2 -mfma -ffp-contract=off (core/CMakeLists.txt):
// intrinsics only, no Eigen, no standard-library templates (ODR).
//
// Both loops walk the columns j of the lower triangle in blocks of four rows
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

namespace {

// One column j whose rows start in block i = j & ~3, handled alone: rows
// above j (and past n) take part as exact zeros.
inline double single_column_times(const double* col, int j, int n, int full_end, __m256i tail,
                                  const double* x, double* acc) {
  const __m256d xj = _mm256_set1_pd(x[j]);
  __m256d dot = _mm256_setzero_pd();
  int i = j & ~3;
  const __m256i lower_in = lanes_from(j - i);
  const __m256i strict_in = lanes_from(j - i + 1);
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
  return horizontal_sum(dot);
}

inline void single_column_rank_one(double* col, int j, int n, int full_end, __m256i tail,
                                   const double* v, __m256d a, __m256d s) {
  int i = j & ~3;
  if (i + 4 <= n) {
    // Full-width store; rows above j get their old value back.
    const __m256d c = _mm256_loadu_pd(col + i);
    const __m256d updated = _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_loadu_pd(v + i))), s);
    _mm256_storeu_pd(col + i, _mm256_blendv_pd(c, updated, _mm256_castsi256_pd(lanes_from(j - i))));
  } else {
    const __m256i in = _mm256_and_si256(lanes_from(j - i), tail);
    const __m256d c = _mm256_maskload_pd(col + i, in);
    _mm256_maskstore_pd(col + i, in,
                        _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_maskload_pd(v + i, in))), s));
  }
  for (i += 4; i < full_end; i += 4) {
    const __m256d c = _mm256_loadu_pd(col + i);
    _mm256_storeu_pd(col + i, _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_loadu_pd(v + i))), s));
  }
  if (i < n) {
    const __m256d c = _mm256_maskload_pd(col + i, tail);
    _mm256_maskstore_pd(col + i, tail,
                        _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(a, _mm256_maskload_pd(v + i, tail))), s));
  }
}

}  // namespace

// Columns go four at a time (a panel j .. j + 3, j a multiple of four): each
// block of the accumulator is loaded and stored once for four columns, and x
// is loaded once for four dot products. y is accumulated in work[0, padded)
// with full-width stores only: a masked store followed by the next load of
// the same block cannot be forwarded and would serialise the columns.
void symmetric_lower_times(const double* q, int n, const double* x, double* y, double* work) noexcept {
  const int full_end = n & ~3;  // blocks [i, i + 4) with i + 4 <= n
  const int padded = (n + 3) & ~3;
  const __m256i tail = lanes_in(full_end, full_end, n);
  double* acc = work;
  double* dots = work + padded;  // sum_{i > j} q_ij x_i, kept apart for the same reason
  for (int i = 0; i < padded; ++i) acc[i] = 0.0;
  const long ld = n;
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double* c0 = q + j * ld;
    const double* c1 = c0 + ld;
    const double* c2 = c1 + ld;
    const double* c3 = c2 + ld;
    const __m256d x0 = _mm256_set1_pd(x[j]), x1 = _mm256_set1_pd(x[j + 1]);
    const __m256d x2 = _mm256_set1_pd(x[j + 2]), x3 = _mm256_set1_pd(x[j + 3]);
    // The panel's 4 x 4 diagonal block: column k takes rows >= k, its dot rows > k.
    const __m256d b0 = _mm256_loadu_pd(c0 + j), b1 = _mm256_loadu_pd(c1 + j);
    const __m256d b2 = _mm256_loadu_pd(c2 + j), b3 = _mm256_loadu_pd(c3 + j);
    const __m256d xb = _mm256_loadu_pd(x + j);
    __m256d a = _mm256_loadu_pd(acc + j);
    a = _mm256_fmadd_pd(b0, x0, a);
    a = _mm256_fmadd_pd(select(lanes_from(1), b1), x1, a);
    a = _mm256_fmadd_pd(select(lanes_from(2), b2), x2, a);
    a = _mm256_fmadd_pd(select(lanes_from(3), b3), x3, a);
    _mm256_storeu_pd(acc + j, a);
    __m256d d0 = _mm256_mul_pd(select(lanes_from(1), b0), xb);
    __m256d d1 = _mm256_mul_pd(select(lanes_from(2), b1), xb);
    __m256d d2 = _mm256_mul_pd(select(lanes_from(3), b2), xb);
    __m256d d3 = _mm256_setzero_pd();
    int i = j + 4;
    for (; i < full_end; i += 4) {
      const __m256d a0 = _mm256_loadu_pd(c0 + i), a1 = _mm256_loadu_pd(c1 + i);
      const __m256d a2 = _mm256_loadu_pd(c2 + i), a3 = _mm256_loadu_pd(c3 + i);
      __m256d yi = _mm256_loadu_pd(acc + i);
      yi = _mm256_fmadd_pd(a0, x0, yi);
      yi = _mm256_fmadd_pd(a1, x1, yi);
      yi = _mm256_fmadd_pd(a2, x2, yi);
      yi = _mm256_fmadd_pd(a3, x3, yi);
      _mm256_storeu_pd(acc + i, yi);
      const __m256d xi = _mm256_loadu_pd(x + i);
      d0 = _mm256_fmadd_pd(a0, xi, d0);
      d1 = _mm256_fmadd_pd(a1, xi, d1);
      d2 = _mm256_fmadd_pd(a2, xi, d2);
      d3 = _mm256_fmadd_pd(a3, xi, d3);
    }
    if (i < n) {
      const __m256d a0 = _mm256_maskload_pd(c0 + i, tail), a1 = _mm256_maskload_pd(c1 + i, tail);
      const __m256d a2 = _mm256_maskload_pd(c2 + i, tail), a3 = _mm256_maskload_pd(c3 + i, tail);
      __m256d yi = _mm256_loadu_pd(acc + i);
      yi = _mm256_fmadd_pd(a0, x0, yi);
      yi = _mm256_fmadd_pd(a1, x1, yi);
      yi = _mm256_fmadd_pd(a2, x2, yi);
      yi = _mm256_fmadd_pd(a3, x3, yi);
      _mm256_storeu_pd(acc + i, yi);
      const __m256d xi = _mm256_maskload_pd(x + i, tail);
      d0 = _mm256_fmadd_pd(a0, xi, d0);
      d1 = _mm256_fmadd_pd(a1, xi, d1);
      d2 = _mm256_fmadd_pd(a2, xi, d2);
      d3 = _mm256_fmadd_pd(a3, xi, d3);
    }
    dots[j] = horizontal_sum(d0);
    dots[j + 1] = horizontal_sum(d1);
    dots[j + 2] = horizontal_sum(d2);
    dots[j + 3] = horizontal_sum(d3);
  }
  for (; j < n; ++j) dots[j] = single_column_times(q + j * ld, j, n, full_end, tail, x, acc);
  for (int k = 0; k < n; ++k) y[k] = acc[k] + dots[k];
}

void lower_rank_one_scaled(double* q, int n, const double* v, double alpha, double scale) noexcept {
  const int full_end = n & ~3;
  const __m256i tail = lanes_in(full_end, full_end, n);
  const __m256d s = _mm256_set1_pd(scale);
  const long ld = n;
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    double* c0 = q + j * ld;
    double* c1 = c0 + ld;
    double* c2 = c1 + ld;
    double* c3 = c2 + ld;
    const __m256d a0 = _mm256_set1_pd(alpha * v[j]), a1 = _mm256_set1_pd(alpha * v[j + 1]);
    const __m256d a2 = _mm256_set1_pd(alpha * v[j + 2]), a3 = _mm256_set1_pd(alpha * v[j + 3]);
    {  // diagonal block: column k updates rows >= k, stores the others back unchanged
      const __m256d vb = _mm256_loadu_pd(v + j);
      double* cols[4] = {c0, c1, c2, c3};
      const __m256d as[4] = {a0, a1, a2, a3};
      for (int k = 0; k < 4; ++k) {
        const __m256d c = _mm256_loadu_pd(cols[k] + j);
        const __m256d updated = _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(as[k], vb)), s);
        _mm256_storeu_pd(cols[k] + j, _mm256_blendv_pd(c, updated, _mm256_castsi256_pd(lanes_from(k))));
      }
    }
    int i = j + 4;
    for (; i < full_end; i += 4) {
      const __m256d vi = _mm256_loadu_pd(v + i);
      _mm256_storeu_pd(c0 + i, _mm256_mul_pd(_mm256_add_pd(_mm256_loadu_pd(c0 + i), _mm256_mul_pd(a0, vi)), s));
      _mm256_storeu_pd(c1 + i, _mm256_mul_pd(_mm256_add_pd(_mm256_loadu_pd(c1 + i), _mm256_mul_pd(a1, vi)), s));
      _mm256_storeu_pd(c2 + i, _mm256_mul_pd(_mm256_add_pd(_mm256_loadu_pd(c2 + i), _mm256_mul_pd(a2, vi)), s));
      _mm256_storeu_pd(c3 + i, _mm256_mul_pd(_mm256_add_pd(_mm256_loadu_pd(c3 + i), _mm256_mul_pd(a3, vi)), s));
    }
    if (i < n) {
      const __m256d vi = _mm256_maskload_pd(v + i, tail);
      double* cols[4] = {c0, c1, c2, c3};
      const __m256d as[4] = {a0, a1, a2, a3};
      for (int k = 0; k < 4; ++k) {
        const __m256d c = _mm256_maskload_pd(cols[k] + i, tail);
        _mm256_maskstore_pd(cols[k] + i, tail, _mm256_mul_pd(_mm256_add_pd(c, _mm256_mul_pd(as[k], vi)), s));
      }
    }
  }
  for (; j < n; ++j) single_column_rank_one(q + j * ld, j, n, full_end, tail, v, _mm256_set1_pd(alpha * v[j]), s);
}

}  // namespace cncfnn::core::avx2
