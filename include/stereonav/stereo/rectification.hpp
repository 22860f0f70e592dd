#pragma once
// Rectification of a raw pair with an OpenCV stereo calibration (cv::stereoRectify with
// CALIB_ZERO_DISPARITY when the file has no R1 R2 P1 P2 Q; cv::initUndistortRectifyMap + cv::remap).
#include <utility>

#include <opencv2/core/mat.hpp>

#include "stereonav/core/image.hpp"
#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::stereo {

class Rectifier {
 public:
  /// Throws Error when the calibration was made for another image size or is not a horizontal pair.
  Rectifier(const StereoCalibration& calibration, int width_px, int height_px);

  std::pair<ImageU8, ImageU8> rectify(const ImageU8& left, const ImageU8& right) const;
  ImageRgb8 rectifyLeft(const ImageRgb8& left) const;
  /// The rectified views' geometry for eq. 10-11.
  const RectifiedGeometry& geometry() const { return geometry_; }
  const StereoCalibration::Rectification& rectification() const { return rectification_; }

 private:
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;
  RectifiedGeometry geometry_;
  StereoCalibration::Rectification rectification_;
};

/// Computes R1 R2 P1 P2 Q for a calibration (cv::stereoRectify, CALIB_ZERO_DISPARITY, alpha 0).
StereoCalibration::Rectification computeRectification(const StereoCalibration& calibration, int width_px,
                                                      int height_px);

}  // namespace stereonav::stereo
