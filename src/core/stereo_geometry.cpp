#include "stereonav/core/stereo_geometry.hpp"

#include <limits>

namespace stereonav {

double RectifiedGeometry::depthFromDisparity(double disparity_px) const {
  const double denom = disparity_px + doffs_px;
  if (!(denom > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return baseline_m * focal_px / denom;  // eq. 10
}

}  // namespace stereonav
