// Aligned storage for large arrays of trivial types: 64-byte aligned, and
// 2 MiB-aligned with transparent huge pages offered from 2 MiB up. Used by
// the jensen back end (and any layout of the cache study) for its arrays.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace pmlab {

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};
template <class T>
using AlignedBuffer = std::unique_ptr<T[], FreeDeleter>;

// Uninitialised storage for n trivial T, 64-byte aligned. Blocks of 2 MiB
// and more are 2 MiB-aligned and offered transparent huge pages: where a 4 KiB
// page fault costs microseconds, faults are most of a build's time
// (experiments/RESULTS.md, "The machine").
template <class T>
AlignedBuffer<T> allocate_aligned(size_t n) {
  constexpr size_t kHuge = size_t(2) << 20;
  size_t bytes = std::max<size_t>(n * sizeof(T), 1);
  void* p;
  if (bytes >= kHuge) {
    bytes = (bytes + kHuge - 1) / kHuge * kHuge;
    p = std::aligned_alloc(kHuge, bytes);
#ifdef MADV_HUGEPAGE
    if (p) madvise(p, bytes, MADV_HUGEPAGE);
#endif
  } else {
    bytes = (bytes + 63) / 64 * 64;  // cache-line aligned: the SoA arrays rely on it
    p = std::aligned_alloc(64, bytes);
  }
  if (!p) throw std::bad_alloc();
  return AlignedBuffer<T>(static_cast<T*>(p));
}

// Offers transparent huge pages for the whole 2 MiB pages inside [p, p +
// bytes), memory allocated elsewhere (a std::vector's reserve) and not yet
// touched: the photon tracer's result, whose 8 MB for 2e5 photons faulted in
// a 4 KiB page at a time took about 25 of a 100 ms trace here.
inline void advise_huge_pages(void* p, size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const uintptr_t first = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (first < end) madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);
#else
  (void)p, (void)bytes;
#endif
}

}  // namespace pmlab
