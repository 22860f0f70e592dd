#pragma once
// Stereo calibration from chessboard pairs: cv::findChessboardCorners + cornerSubPix on each view,
// cv::calibrateCamera per camera, then cv::stereoCalibrate refining both jointly, and
// cv::stereoRectify. Reports the RMS reprojection error and the epipolar (vertical) error of the
// corners after rectification, the number a person checks first.
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "stereonav/core/image.hpp"
#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::stereo {

struct ChessboardSpec {
  int inner_cols = 9;    ///< inner corners along a row
  int inner_rows = 6;
  double square_m = 0.025;
  void validate() const;
};

struct CalibrationPair {
  std::string name;  ///< for messages (file names)
  ImageU8 left, right;
};

struct StereoCalibrationResult {
  StereoCalibration calibration;  ///< with its rectification filled in
  double rms_px = 0;              ///< cv::stereoCalibrate's RMS reprojection error
  double epipolar_error_px = 0;   ///< mean |v_left - v_right| of the corners after rectification
  std::vector<std::string> used, rejected;  ///< pairs with / without the board found in both views
};

/// Throws Error when images differ in size or the board is found in fewer than 3 pairs.
StereoCalibrationResult calibrateStereo(const std::vector<CalibrationPair>& pairs, const ChessboardSpec& board);

/// The rectified side-by-side view of a pair with horizontal lines every 20 px, for a person to check
/// that features lie on the same line in both halves. BGR.
cv::Mat rectifiedSideBySide(const StereoCalibration& calibration, const ImageU8& left, const ImageU8& right);

}  // namespace stereonav::stereo
