#pragma once
// What the kernel says of this process's memory (Linux /proc/self/status), for soak runs and benchmarks.
#include <string_view>

namespace stereonav {

/// A "VmRSS:"-style field of /proc/self/status in kB (VmRSS: resident now, VmHWM: the peak), or -1
/// where there is no such file or field.
long processStatusKilobytes(std::string_view field);

}  // namespace stereonav
