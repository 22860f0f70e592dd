#include "stereonav/stereo/opencv_peer.hpp"

#include <limits>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "opencv_bridge.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::stereo {
namespace {

/// OpenCV's 1/16-pixel disparities as float pixels; below min_disparity (OpenCV's invalid) is NaN.
DisparityImage fromFixedPoint(const cv::Mat& disp16, int min_disparity) {
  DisparityImage out(disp16.cols, disp16.rows);
  for (int v = 0; v < disp16.rows; ++v) {
    const auto* src = disp16.ptr<std::int16_t>(v);
    float* dst = out.row(v);
    for (int u = 0; u < disp16.cols; ++u) {
      dst[u] = src[u] < 16 * min_disparity ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(src[u]) / 16.0f;
    }
  }
  return out;
}

}  // namespace

DisparityImage opencvStereoBM(const ImageU8& left, const ImageU8& right, const OpenCvBmSettings& s) {
  if (s.num_disparities <= 0 || s.num_disparities % 16 != 0) {
    throw Error(fmt::format("cv::StereoBM needs num_disparities a positive multiple of 16, not {}", s.num_disparities));
  }
  if (s.block_size < 5 || s.block_size % 2 == 0) {
    throw Error(fmt::format("cv::StereoBM needs an odd block size >= 5, not {}", s.block_size));
  }
  auto bm = cv::StereoBM::create(s.num_disparities, s.block_size);
  bm->setSpeckleWindowSize(s.speckle_window_px);
  bm->setSpeckleRange(s.speckle_range_px * 16);  // StereoBM's range is in its 1/16 px units
  bm->setDisp12MaxDiff(s.lr_max_diff_px);
  cv::Mat disp16;
  bm->compute(detail::asMat(left), detail::asMat(right), disp16);
  return fromFixedPoint(disp16, 0);
}

DisparityImage opencvStereoSGBM(const ImageU8& left, const ImageU8& right, const OpenCvSgbmSettings& s) {
  if (s.num_disparities <= 0 || s.num_disparities % 16 != 0) {
    throw Error(fmt::format("cv::StereoSGBM needs num_disparities a positive multiple of 16, not {}", s.num_disparities));
  }
  if (s.block_size < 1 || s.block_size % 2 == 0) {
    throw Error(fmt::format("cv::StereoSGBM needs an odd block size >= 1, not {}", s.block_size));
  }
  auto sgbm = cv::StereoSGBM::create(0, s.num_disparities, s.block_size, s.p1, s.p2);
  sgbm->setMode(s.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY : cv::StereoSGBM::MODE_SGBM);
  cv::Mat disp16;
  sgbm->compute(detail::asMat(left), detail::asMat(right), disp16);
  return fromFixedPoint(disp16, 0);
}

}  // namespace stereonav::stereo
