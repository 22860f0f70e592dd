#pragma once
// Disparity against ground truth, Middlebury style: over the pixels with ground truth (and, with a
// mask, over the non-occluded ones), the share of bad pixels (|d - d_gt| > t) for t = 0.5, 1, 2, 4 px,
// where an invalid estimate counts as bad; density; and the mean absolute error of the valid ones.
#include <array>
#include <optional>

#include "stereonav/core/image.hpp"

namespace stereonav::stereo {

struct DisparityMetrics {
  static constexpr std::array<double, 4> kThresholdsPx{0.5, 1.0, 2.0, 4.0};
  long long evaluated_pixels = 0;          ///< pixels with ground truth (and inside the mask)
  std::array<double, 4> bad_fraction{};    ///< per threshold in kThresholdsPx; invalid = bad
  double density = 0.0;                    ///< share of evaluated pixels with an estimate
  double mean_abs_error_px = 0.0;          ///< over evaluated pixels with an estimate
  double badAt(double threshold_px) const;
};

/// `ground_truth`: NaN = unknown. `mask`: non-zero = evaluate. Sizes must match (throws Error).
DisparityMetrics evaluateDisparity(const DisparityImage& estimate, const DisparityImage& ground_truth,
                                   const ImageU8* mask = nullptr);

/// Middlebury's "non-occluded" mask from a left view's true disparity: 255 where the pixel's truth is
/// known and the right camera sees it too, 0 where it is unknown, falls outside the right image, or is
/// hidden there behind something nearer (the left view warped into the right one with a z-buffer;
/// `tolerance_px` of disparity absorbs a slanted surface's neighbouring samples).
ImageU8 visibleInRight(const DisparityImage& left_truth, float tolerance_px = 1.0f);

}  // namespace stereonav::stereo
