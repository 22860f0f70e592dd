#pragma once
// Many independent runs at a time (bench-nav's missions, positioning-eval's seeds, map-eval's worlds).
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace stereonav {

/// A job count as given (0 = one per core), checked: Error for a count outside [0, 256].
int resolveJobs(int jobs);

/// Calls body(i) for every i in [0, count) on `jobs` threads, each i once, in no set order. An
/// exception thrown by body(i) does not stop the others: its message is returned at [i] ("" = none).
std::vector<std::string> runInParallel(std::size_t count, int jobs, const std::function<void(std::size_t)>& body);

}  // namespace stereonav
