#pragma once
// Binary little-endian PLY with per-vertex colour (opens in MeshLab and CloudCompare).
#include <filesystem>

#include "stereonav/core/point_cloud.hpp"

namespace stereonav::io {

/// Writes x y z (float, metres, camera frame) and red green blue (uchar). Atomic.
void writePly(const std::filesystem::path& path, const CameraPointCloud& points);

}  // namespace stereonav::io
