#pragma once
#include <vector>

#include "stereonav/core/image.hpp"

namespace stereonav {

/// A 3D point in the (left, rectified) camera frame: x right, y down, z forward [m],
/// with the pixel it came from and its colour.
struct CameraPoint {
  float x_m = 0, y_m = 0, z_m = 0;
  int u_px = 0, v_px = 0;
  Rgb8 colour;
};

using CameraPointCloud = std::vector<CameraPoint>;

}  // namespace stereonav
