#pragma once
// Calibration types. The reference camera is the LEFT one, everywhere in stereonav (the paper
// measures its offsets from the right camera; geometry/ converts where the mount is described).
#include <optional>

#include <Eigen/Core>

namespace stereonav {

/// A rectified stereo pair's geometry, all that eq. 10-11 need.
/// Camera frame (left, rectified): x right, y down, z forward, metres.
struct RectifiedGeometry {
  int width_px = 0;
  int height_px = 0;
  double focal_px = 0.0;   ///< f of eq. 10, the same for both rectified views [px]
  double cx_px = 0.0;      ///< principal point of the left view [px]
  double cy_px = 0.0;
  double baseline_m = 0.0; ///< B of eq. 10 [m], > 0
  double doffs_px = 0.0;   ///< cx_right - cx_left (Middlebury "doffs"); 0 for CALIB_ZERO_DISPARITY

  /// eq. 10 with the principal-point offset: z = B f / (d + doffs); NaN when not in front.
  double depthFromDisparity(double disparity_px) const;
  /// Inverse of eq. 10.
  double disparityFromDepth(double depth_m) const { return baseline_m * focal_px / depth_m - doffs_px; }
};

/// A raw (unrectified) stereo calibration, as cv::stereoCalibrate / cv::stereoRectify write it:
/// M1 D1 M2 D2 R T, and optionally R1 R2 P1 P2 Q. T is in metres (see docs/formats.md).
struct StereoCalibration {
  int width_px = 0;   ///< image size the calibration was made for; 0 when the file did not say
  int height_px = 0;
  Eigen::Matrix3d M1 = Eigen::Matrix3d::Identity();
  Eigen::VectorXd D1 = Eigen::VectorXd::Zero(5);
  Eigen::Matrix3d M2 = Eigen::Matrix3d::Identity();
  Eigen::VectorXd D2 = Eigen::VectorXd::Zero(5);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< rotation of the right camera w.r.t. the left
  Eigen::Vector3d T = Eigen::Vector3d::Zero();      ///< translation, left -> right camera [m]
  struct Rectification {
    Eigen::Matrix3d R1, R2;
    Eigen::Matrix<double, 3, 4> P1, P2;
    Eigen::Matrix4d Q;
  };
  std::optional<Rectification> rectification;
};

}  // namespace stereonav
