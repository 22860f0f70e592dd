#pragma once
// §III.A, eq. 10-11: depth and 3D points from disparity, with the principal point:
//   z = B f / (d + doffs),   x = z (u - cx) / f,   y = z (v - cy) / f     (left camera frame, metres)
#include "stereonav/core/image.hpp"
#include "stereonav/core/point_cloud.hpp"
#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::stereo {

/// eq. 10 per pixel; NaN where the disparity is invalid or the point would not be in front.
/// The overloads writing into `out` reuse its memory (a robot calls them every cycle).
void depthFromDisparity(const DisparityImage& disparity, const RectifiedGeometry& geometry, DepthImage& out);
inline DepthImage depthFromDisparity(const DisparityImage& disparity, const RectifiedGeometry& geometry) {
  DepthImage out;
  depthFromDisparity(disparity, geometry, out);
  return out;
}

struct ReprojectOptions {
  double max_depth_m = 50.0;  ///< points farther than this are dropped (stereo is meaningless there)
};

/// eq. 10-11 for every valid pixel; colour from `colour` when given (same size), else grey 200.
void reprojectToPoints(const DisparityImage& disparity, const RectifiedGeometry& geometry, const ImageRgb8* colour,
                       const ReprojectOptions& options, CameraPointCloud& out);
inline CameraPointCloud reprojectToPoints(const DisparityImage& disparity, const RectifiedGeometry& geometry,
                                          const ImageRgb8* colour = nullptr, const ReprojectOptions& options = {}) {
  CameraPointCloud out;
  reprojectToPoints(disparity, geometry, colour, options, out);
  return out;
}

/// Inverse of eq. 10-11: the pixel and disparity at which a camera-frame point is seen.
struct PixelDisparity {
  double u_px, v_px, disparity_px;
};
PixelDisparity projectPoint(double x_m, double y_m, double z_m, const RectifiedGeometry& geometry);

}  // namespace stereonav::stereo
