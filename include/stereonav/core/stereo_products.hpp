#pragma once
// What one rectified pair becomes: disparity, and with a geometry depth and 3D points (eq. 10-11),
// with the time each stage took.
#include <optional>
#include <string>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/core/point_cloud.hpp"

namespace stereonav {

struct StageTime {
  std::string stage;
  double ms;
};

struct StereoProducts {
  DisparityImage disparity;
  std::optional<DepthImage> depth;         ///< with a geometry
  std::optional<CameraPointCloud> points;  ///< with a geometry
  std::vector<StageTime> timings;
};

}  // namespace stereonav
