#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/stereo/evaluation.hpp"

namespace stereonav::stereo {
namespace {

TEST(Evaluation, InvalidCountsAsBadAndUnknownTruthIsSkipped) {
  const float nan = std::nanf("");
  DisparityImage gt(5, 1), est(5, 1);
  const float g[5] = {10, 10, 10, 10, nan};
  const float e[5] = {10.2f, 11.5f, 13.0f, nan, 3.0f};
  for (int u = 0; u < 5; ++u) {
    gt(u, 0) = g[u];
    est(u, 0) = e[u];
  }
  const DisparityMetrics m = evaluateDisparity(est, gt);
  EXPECT_EQ(m.evaluated_pixels, 4);
  EXPECT_DOUBLE_EQ(m.badAt(0.5), 3.0 / 4);  // 1.5, 3.0 and the invalid one
  EXPECT_DOUBLE_EQ(m.badAt(1.0), 3.0 / 4);
  EXPECT_DOUBLE_EQ(m.badAt(2.0), 2.0 / 4);
  EXPECT_DOUBLE_EQ(m.badAt(4.0), 1.0 / 4);
  EXPECT_DOUBLE_EQ(m.density, 3.0 / 4);
  EXPECT_NEAR(m.mean_abs_error_px, (0.2 + 1.5 + 3.0) / 3, 1e-6);
  ImageU8 mask(5, 1, 255);
  mask(3, 0) = 0;
  const DisparityMetrics masked = evaluateDisparity(est, gt, &mask);
  EXPECT_EQ(masked.evaluated_pixels, 3);
  EXPECT_DOUBLE_EQ(masked.density, 1.0);
}

TEST(Evaluation, VisibleInRightMasksWhatANearerSurfaceHidesAndWhatLeavesTheImage) {
  // Far background (8 px) left of column 40, a near box (20 px) from there: in the right view the box
  // moves 12 px further left than the background, covering the background's columns 28..39.
  DisparityImage gt(80, 2);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 80; ++u) gt(u, v) = u < 40 ? 8.0f : 20.0f;
  gt(60, 1) = std::nanf("");
  const ImageU8 visible = visibleInRight(gt);
  for (int u = 0; u < 80; ++u) {
    const bool outside = u < (u < 40 ? 8 : 20);  // u - d < 0
    const bool hidden = u >= 28 && u < 40;
    EXPECT_EQ(visible(u, 0), outside || hidden ? 0 : 255) << "column " << u;
  }
  EXPECT_EQ(visible(60, 1), 0);  // unknown truth
  EXPECT_EQ(visible(61, 1), 255);
  // A slanted surface (the disparity changing by 0.5 px a column) stays visible.
  DisparityImage ramp(80, 1);
  for (int u = 0; u < 80; ++u) ramp(u, 0) = 10.0f + 0.5f * static_cast<float>(u) / 2.0f;
  const ImageU8 seen = visibleInRight(ramp);
  for (int u = 20; u < 80; ++u) EXPECT_EQ(seen(u, 0), 255) << "column " << u;
}

TEST(Evaluation, SizesMustMatch) {
  EXPECT_THROW(evaluateDisparity(DisparityImage(4, 4), DisparityImage(5, 4)), Error);
  ImageU8 mask(3, 3);
  EXPECT_THROW(evaluateDisparity(DisparityImage(4, 4), DisparityImage(4, 4), &mask), Error);
}

}  // namespace
}  // namespace stereonav::stereo
