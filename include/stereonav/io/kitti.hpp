#pragma once
// KITTI odometry's calib.txt (the layout of ../shared/data/sequences/): rows `P0: ...` and
// `P1: ...`, the 3x4 projection matrices of the rectified left and right grey cameras.
#include <filesystem>

#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::io {

/// The rectified geometry for images of `width_px` x `height_px`: focal and principal point from P0,
/// baseline -P1[0,3] / P1[0,0]. Throws Error naming the file and the missing or malformed row.
RectifiedGeometry readKittiCalibration(const std::filesystem::path& path, int width_px, int height_px);

}  // namespace stereonav::io
