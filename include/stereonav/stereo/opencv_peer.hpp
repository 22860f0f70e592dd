#pragma once
// cv::StereoBM, the peer stereonav's matcher is measured against (accuracy tables, benchmarks).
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

}  // namespace stereonav::stereo
