#pragma once
// How a program keeps the memory it frees. A process-wide setting, so programs call it once at start
// (the stereonav tool and the benchmarks do); the library itself never does. And an allocator for
// the few large buffers of a frame, in huge pages where the kernel offers them.
#include <cstddef>
#include <new>

namespace stereonav {

/// Memory of at least `bytes`, aligned to 2 MB and marked for transparent huge pages (madvise), so
/// that the first touch of a buffer of many MB faults in a page per 2 MB instead of per 4 kB (in a
/// virtual machine a 4 kB fault is dear). Throws std::bad_alloc. Release with releaseHugePages.
void* allocateHugePages(std::size_t bytes);
void releaseHugePages(void* p) noexcept;

/// std::allocator's stand-in for large vectors (std::vector<T, HugePageAllocator<T>>).
template <typename T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocateHugePages(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) noexcept { releaseHugePages(p); }
  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
};

/// Keeps freed memory for the next frame instead of handing it back to the kernel: glibc returns
/// blocks over its mmap threshold, and the heap's free top over its trim threshold, at once, and each
/// frame then faults the same pages in again (OpenCV's corner detector allocates a few MB a call).
/// After this, blocks up to 32 MB come from the heap and up to 64 MB of free heap top are kept.
/// Measured (bench/vo_bench.cpp): a visual odometry keyframe of a KITTI 1226x370 pair 52 -> 15 ms.
/// Does nothing outside glibc.
void retainFreedMemory();

}  // namespace stereonav
