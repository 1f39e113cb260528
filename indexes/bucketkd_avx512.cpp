// The bucketkd kernel for AVX-512 (compiled with -mavx512f -mavx512vl: see
// CMakeLists.txt and bucketkd_kernel.h): a block's eight distances as in
// AVX2, the keys within the bound packed by one vpcompressq into a register
// and stored whole (a compress straight to memory is microcoded on AMD's
// Zen 4: far slower). What AVX-512 adds here is that compress and the masks;
// sixteen lanes would halve arithmetic that is not the bottleneck.
// GCC 12's AVX-512 headers start the maskz intrinsics from an undefined
// vector (GCC bug 105593): a false "may be used uninitialized".
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <immintrin.h>

#include <cstdint>

#include "indexes/bucketkd_search.h"

namespace pmlab::bucketkd {

namespace {

struct Avx512Lanes {
  static uint32_t scan(const TreeView& t, uint32_t first, uint32_t n, const float q[3], float bound,
                       uint64_t* out) {
    const __m256 qx = _mm256_set1_ps(q[0]), qy = _mm256_set1_ps(q[1]), qz = _mm256_set1_ps(q[2]);
    const __m256 b = _mm256_set1_ps(bound);
    uint32_t c = 0;
    for (uint32_t i = 0; i < n; i += kBlock) {
      const float* block = t.blocks + 4 * (first + i);  // 32-byte aligned
      const __mmask8 lanes = n - i >= kBlock ? __mmask8(0xFF) : __mmask8((1u << (n - i)) - 1);
      const __m256 dx = _mm256_sub_ps(_mm256_load_ps(block), qx);
      const __m256 dy = _mm256_sub_ps(_mm256_load_ps(block + kBlock), qy);
      const __m256 dz = _mm256_sub_ps(_mm256_load_ps(block + 2 * kBlock), qz);
      const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                      _mm256_mul_ps(dz, dz));
      const __mmask8 ok = _mm256_mask_cmp_ps_mask(lanes, d2, b, _CMP_LE_OQ);
      const __m256i ids = _mm256_castps_si256(_mm256_load_ps(block + 3 * kBlock));
      const __m512i keys =
          _mm512_or_si512(_mm512_cvtepu32_epi64(ids),
                          _mm512_slli_epi64(_mm512_cvtepu32_epi64(_mm256_castps_si256(d2)), 32));
      _mm512_storeu_si512(out + c, _mm512_maskz_compress_epi64(ok, keys));
      c += uint32_t(__builtin_popcount(ok));
    }
    return c;
  }

  static uint32_t partition(const uint64_t* src, uint32_t m, uint64_t pivot, uint64_t* low,
                            uint64_t* high) {
    const __m512i p = _mm512_set1_epi64(int64_t(pivot));
    uint32_t l = 0, h = 0;
    for (uint32_t i = 0; i < m; i += 8) {
      const __mmask8 lanes = m - i >= 8 ? __mmask8(0xFF) : __mmask8((1u << (m - i)) - 1);
      const __m512i v = _mm512_maskz_loadu_epi64(lanes, src + i);
      const __mmask8 below = _mm512_mask_cmple_epu64_mask(lanes, v, p);
      const __mmask8 above = __mmask8(lanes & ~below);
      _mm512_storeu_si512(low + l, _mm512_maskz_compress_epi64(below, v));
      _mm512_storeu_si512(high + h, _mm512_maskz_compress_epi64(above, v));
      l += uint32_t(__builtin_popcount(below)), h += uint32_t(__builtin_popcount(above));
    }
    return l;
  }
};

}  // namespace

PMLAB_BUCKETKD_ENTRY_POINTS(avx512, Avx512Lanes)

}  // namespace pmlab::bucketkd
