#include "stereonav/core/memory.hpp"

#include <algorithm>
#include <cstdlib>  // defines __GLIBC__ where it is glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace stereonav {

void retainFreedMemory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // (setting it also stops glibc's own adjusting of both)
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

void* allocateHugePages(std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t size = std::max(kHuge, (bytes + kHuge - 1) / kHuge * kHuge);
  void* p = std::aligned_alloc(kHuge, size);
  if (p == nullptr) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  madvise(p, size, MADV_HUGEPAGE);  // advice: without THP the pages stay 4 kB, which is no error
#endif
  return p;
}

void releaseHugePages(void* p) noexcept { std::free(p); }

}  // namespace stereonav
