#pragma once
// How a program keeps the memory it frees. A process-wide setting, so programs call it once at start
// (the stereonav tool and the benchmarks do); the library itself never does.

namespace stereonav {

/// Keeps freed memory for the next frame instead of handing it back to the kernel: glibc returns
/// blocks over its mmap threshold, and the heap's free top over its trim threshold, at once, and each
/// frame then faults the same pages in again (OpenCV's corner detector allocates a few MB a call).
/// After this, blocks up to 32 MB come from the heap and up to 64 MB of free heap top are kept.
/// Measured (bench/vo_bench.cpp): a visual odometry keyframe of a KITTI 1226x370 pair 52 -> 15 ms.
/// Does nothing outside glibc.
void retainFreedMemory();

}  // namespace stereonav
