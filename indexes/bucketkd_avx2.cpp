// The bucketkd kernel for AVX2 (compiled with -mavx2: see CMakeLists.txt and
// bucketkd_kernel.h): a block's eight distances at once, the ones within the
// bound packed by a permutation from a table, four keys at a time.
#include <immintrin.h>

#include <cstdint>

#include "indexes/bucketkd_search.h"

namespace pmlab::bucketkd {

namespace {

// For each 4-bit mask, the 32-bit lane indices that move the chosen 64-bit
// lanes to the front, in order.
struct CompressTable {
  alignas(32) int32_t perm[16][8];
  constexpr CompressTable() : perm() {
    for (int m = 0; m < 16; ++m) {
      int out = 0;
      for (int lane = 0; lane < 4; ++lane)
        if (m >> lane & 1) perm[m][2 * out] = 2 * lane, perm[m][2 * out + 1] = 2 * lane + 1, ++out;
    }
  }
};
constexpr CompressTable kCompress;

inline __m256i keys_of(__m128i ids, __m128i bits) {
  return _mm256_or_si256(_mm256_cvtepu32_epi64(ids),
                         _mm256_slli_epi64(_mm256_cvtepu32_epi64(bits), 32));
}

inline uint32_t put(uint64_t* out, __m256i keys, int mask) {
  const __m256i perm = _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompress.perm[mask]));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), _mm256_permutevar8x32_epi32(keys, perm));
  return uint32_t(__builtin_popcount(unsigned(mask)));
}

struct Avx2Lanes {
  static uint32_t scan(const TreeView& t, uint32_t first, uint32_t n, const float q[3], float bound,
                       uint64_t* out) {
    const __m256 qx = _mm256_set1_ps(q[0]), qy = _mm256_set1_ps(q[1]), qz = _mm256_set1_ps(q[2]);
    const __m256 b = _mm256_set1_ps(bound);
    uint32_t c = 0;
    for (uint32_t i = 0; i < n; i += kBlock) {
      const float* block = t.blocks + 4 * (first + i);  // 32-byte aligned
      const __m256 dx = _mm256_sub_ps(_mm256_load_ps(block), qx);
      const __m256 dy = _mm256_sub_ps(_mm256_load_ps(block + kBlock), qy);
      const __m256 dz = _mm256_sub_ps(_mm256_load_ps(block + 2 * kBlock), qz);
      const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                      _mm256_mul_ps(dz, dz));
      int mask = _mm256_movemask_ps(_mm256_cmp_ps(d2, b, _CMP_LE_OQ));
      if (n - i < kBlock) mask &= (1 << (n - i)) - 1;  // the leaf's padding
      const __m256i ids = _mm256_castps_si256(_mm256_load_ps(block + 3 * kBlock));
      const __m256i bits = _mm256_castps_si256(d2);
      c += put(out + c, keys_of(_mm256_castsi256_si128(ids), _mm256_castsi256_si128(bits)),
               mask & 15);
      c +=
          put(out + c, keys_of(_mm256_extracti128_si256(ids, 1), _mm256_extracti128_si256(bits, 1)),
              mask >> 4);
    }
    return c;
  }

  // Four keys a step: AVX2 compares signed 64-bit lanes, so both sides are
  // offset by 2^63 first.
  static uint32_t partition(const uint64_t* src, uint32_t m, uint64_t pivot, uint64_t* low,
                            uint64_t* high) {
    const __m256i flip = _mm256_set1_epi64x(int64_t(uint64_t(1) << 63));
    const __m256i p = _mm256_xor_si256(_mm256_set1_epi64x(int64_t(pivot)), flip);
    uint32_t l = 0, h = 0, i = 0;
    for (; i + 4 <= m; i += 4) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + i));
      const int above =
          _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_xor_si256(v, flip), p)));
      l += put(low + l, v, ~above & 15);
      h += put(high + h, v, above);
    }
    for (; i < m; ++i) {
      const uint64_t v = src[i];
      const bool below = v <= pivot;
      low[l] = v, high[h] = v;
      l += below, h += !below;
    }
    return l;
  }
};

}  // namespace

PMLAB_BUCKETKD_ENTRY_POINTS(avx2, Avx2Lanes)

}  // namespace pmlab::bucketkd
