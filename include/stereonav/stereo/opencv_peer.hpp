#pragma once
// cv::StereoBM and cv::StereoSGBM, the peers stereonav's matchers are measured against (accuracy
// tables, benchmarks).
#include "stereonav/core/image.hpp"

namespace stereonav::stereo {

struct OpenCvBmSettings {
  int num_disparities = 64;  ///< multiple of 16 (StereoBM's rule)
  int block_size = 9;        ///< odd, >= 5 (StereoBM's rule)
  // The rest at StereoBM's own defaults unless set: x-Sobel cap 31, texture 10, uniqueness 15.
  int speckle_window_px = 0;
  int speckle_range_px = 0;
  int lr_max_diff_px = -1;
};

/// StereoBM's disparity as float pixels, NaN where it marks a pixel invalid. Throws Error when the
/// settings break StereoBM's rules.
DisparityImage opencvStereoBM(const ImageU8& left, const ImageU8& right, const OpenCvBmSettings& settings);

struct OpenCvSgbmSettings {
  int num_disparities = 64;  ///< multiple of 16 (StereoSGBM's rule)
  int block_size = 5;        ///< odd, >= 1
  int p1 = 8 * 5 * 5;        ///< OpenCV's suggestion, 8 * channels * block^2
  int p2 = 32 * 5 * 5;       ///< 32 * channels * block^2
  bool three_way = false;    ///< MODE_SGBM_3WAY (its fastest) instead of MODE_SGBM (5 paths)
  // The rest at StereoSGBM's defaults (its left-right check at 1 px, no uniqueness, no speckle filter).
};

/// StereoSGBM's disparity as float pixels, NaN where it marks a pixel invalid. Throws Error when the
/// settings break StereoSGBM's rules.
DisparityImage opencvStereoSGBM(const ImageU8& left, const ImageU8& right, const OpenCvSgbmSettings& settings);

}  // namespace stereonav::stereo
