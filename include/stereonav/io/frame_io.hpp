#pragma once
// frame.yaml (docs/formats.md): what a stereo frame needs besides its two images to be mapped: the
// rectified geometry (eq. 10-11), the head's pan and tilt (eq. 12) and the robot's pose. OpenCV YAML,
// so cv::FileStorage reads it too. `stereonav sim render` writes one beside left.png and right.png.
#include <filesystem>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::io {

struct FrameInfo {
  RectifiedGeometry geometry;
  double pan_rad = 0, tilt_rad = 0;
  Pose3 pose;  ///< the robot's (estimated) pose when the frame was taken
};

void writeFrameInfo(const std::filesystem::path& path, const FrameInfo& info);
/// Throws Error naming the file and the missing or bad field.
FrameInfo readFrameInfo(const std::filesystem::path& path);

}  // namespace stereonav::io
