#pragma once
// A top view of a world for people: floor, objects by kind (height as shade), ferrous objects with
// their field's reach, start pose and goal, a metre grid and a scale bar. BGR image.
#include <opencv2/core/mat.hpp>

#include "stereonav/sim/world.hpp"

namespace stereonav::sim {

struct TopView {
  cv::Mat image;
  double px_per_m = 80.0;
  double x0_m = 0, y0_m = 0;  ///< world point at the image's lower left corner (below the caption's band)
  cv::Point toPixel(double x_m, double y_m) const;
};

TopView drawTopView(const World& world, double px_per_m = 80.0);

}  // namespace stereonav::sim
