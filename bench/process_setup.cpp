// The benchmarks run with the memory setting of the stereonav program (core/memory.hpp), set before
// main() runs the first benchmark: what is measured is what the robot runs.
#include "stereonav/core/memory.hpp"

namespace {
const bool kRetained = (stereonav::retainFreedMemory(), true);
}  // namespace
