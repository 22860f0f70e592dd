#pragma once
// The memory a piece of work touches at its peak, for the benchmarks' "peak_MB" counters: run once in a
// forked child whose heap has given its free memory back (malloc_trim) and whose peak RSS was reset
// (/proc/self/clear_refs 5), so that every buffer the work allocates, even one it frees before
// returning (cv::StereoSGBM's), is counted once. Linux only; -1 where it cannot be measured.
#include <functional>

namespace stereonav::bench {

double peakMegabytes(const std::function<void()>& work);

}  // namespace stereonav::bench
