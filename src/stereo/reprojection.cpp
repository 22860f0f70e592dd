#include "stereonav/stereo/reprojection.hpp"

#include <cmath>
#include <limits>

#include "stereonav/core/error.hpp"

namespace stereonav::stereo {

void depthFromDisparity(const DisparityImage& disparity, const RectifiedGeometry& g, DepthImage& depth) {
  if (!sameSize(depth, disparity)) depth = DepthImage(disparity.width(), disparity.height());
  const float* src = disparity.data();
  float* dst = depth.data();
  for (std::size_t i = 0; i < disparity.size(); ++i) {
    dst[i] = std::isfinite(src[i]) ? static_cast<float>(g.depthFromDisparity(src[i]))  // eq. 10
                                   : std::numeric_limits<float>::quiet_NaN();
  }
}

void reprojectToPoints(const DisparityImage& disparity, const RectifiedGeometry& g, const ImageRgb8* colour,
                       const ReprojectOptions& options, CameraPointCloud& points) {
  STEREONAV_CHECK(colour == nullptr || sameSize(*colour, disparity), "colour image must match the disparity");
  points.clear();
  const double inv_f = 1.0 / g.focal_px;
  for (int v = 0; v < disparity.height(); ++v) {
    const float* row = disparity.row(v);
    for (int u = 0; u < disparity.width(); ++u) {
      if (!std::isfinite(row[u])) continue;
      const double z = g.depthFromDisparity(row[u]);  // eq. 10
      if (!(z > 0.0) || z > options.max_depth_m) continue;
      CameraPoint p;
      p.x_m = static_cast<float>(z * (u - g.cx_px) * inv_f);  // eq. 11
      p.y_m = static_cast<float>(z * (v - g.cy_px) * inv_f);
      p.z_m = static_cast<float>(z);
      p.u_px = u;
      p.v_px = v;
      p.colour = colour ? (*colour)(u, v) : Rgb8{200, 200, 200};
      points.push_back(p);
    }
  }
}

PixelDisparity projectPoint(double x_m, double y_m, double z_m, const RectifiedGeometry& g) {
  return PixelDisparity{g.cx_px + g.focal_px * x_m / z_m, g.cy_px + g.focal_px * y_m / z_m,
                        g.disparityFromDepth(z_m)};
}

}  // namespace stereonav::stereo
