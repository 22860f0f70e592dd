#include "matcher_common.hpp"

#include <algorithm>
#include <limits>
#include <thread>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::stereo::detail {

void requireStereoPair(const ImageU8& left, const ImageU8& right) {
  if (left.empty() || right.empty()) throw Error("stereo pair: an image is empty");
  if (!sameSize(left, right)) {
    throw Error(fmt::format("stereo pair: left is {}x{} but right is {}x{}: both images must have the same size",
                            left.width(), left.height(), right.width(), right.height()));
  }
}

void validateDisparityRange(int min_disparity_px, int num_disparities, int max_num) {
  requireThat(min_disparity_px >= 0, "min_disparity_px", min_disparity_px, ">= 0 (disparity d >= 0, left reference)");
  requireThat(num_disparities > 0, "num_disparities", num_disparities, "> 0");
  requireThat(num_disparities <= max_num, "num_disparities", num_disparities, fmt::format("<= {}", max_num));
}

void validateRangeFits(int min_disparity_px, int num_disparities, int width_px) {
  requireThat(min_disparity_px + num_disparities <= width_px, "min_disparity_px + num_disparities",
              min_disparity_px + num_disparities, fmt::format("<= the image width {}", width_px));
}

int bandThreads(int requested, int height_px) {
  const int n = requested == 0 ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : requested;
  return std::clamp(n, 1, std::max(1, height_px / 8));
}

void removeSpeckles(std::vector<std::int16_t>& disparity_int, int width_px, int height_px, int window_px,
                    int range_px, cv::Mat& buffer, DisparityImage& disparity) {
  constexpr std::int16_t kInvalid = -1;
  cv::Mat ints(height_px, width_px, CV_16SC1, disparity_int.data());
  cv::filterSpeckles(ints, kInvalid, window_px, range_px, buffer);
  float* out = disparity.data();
  for (std::size_t i = 0; i < disparity_int.size(); ++i) {
    if (disparity_int[i] == kInvalid) out[i] = std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace stereonav::stereo::detail
