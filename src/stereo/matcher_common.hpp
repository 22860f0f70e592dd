#pragma once
// Private to the stereo module: what both matchers do around their kernels.
#include <chrono>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "stereonav/core/image.hpp"

namespace stereonav::stereo::detail {

/// Throws Error unless both images are non-empty and of one size.
void requireStereoPair(const ImageU8& left, const ImageU8& right);
/// The rules of a disparity range [min, min + num) of at most `max_num` disparities (Error naming the field).
void validateDisparityRange(int min_disparity_px, int num_disparities, int max_num);
/// The range must fit in the image's width.
void validateRangeFits(int min_disparity_px, int num_disparities, int width_px);
/// Threads for `requested` (0 = all hardware threads), at most one per 8 rows.
int bandThreads(int requested, int height_px);
/// cv::filterSpeckles on the integer winners (-1 = invalid), then NaN in `disparity` where removed.
void removeSpeckles(std::vector<std::int16_t>& disparity_int, int width_px, int height_px, int window_px,
                    int range_px, cv::Mat& buffer, DisparityImage& disparity);
inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace stereonav::stereo::detail
