#pragma once
// PFM, Middlebury's float image format: "Pf\n<w> <h>\n<scale>\n", rows bottom to top,
// little-endian when scale < 0. Invalid disparity is NaN in memory and +inf in the file
// (Middlebury convention, DESIGN.md).
#include <filesystem>

#include "stereonav/core/image.hpp"

namespace stereonav::io {

/// Writes a single-channel float image; NaN is written as +inf. Atomic.
void writePfm(const std::filesystem::path& path, const ImageF32& image);
/// Reads a single-channel PFM (either endianness); +inf and NaN become NaN. Throws Error.
ImageF32 readPfm(const std::filesystem::path& path);

}  // namespace stereonav::io
