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

TEST(Evaluation, SizesMustMatch) {
  EXPECT_THROW(evaluateDisparity(DisparityImage(4, 4), DisparityImage(5, 4)), Error);
  ImageU8 mask(3, 3);
  EXPECT_THROW(evaluateDisparity(DisparityImage(4, 4), DisparityImage(4, 4), &mask), Error);
}

}  // namespace
}  // namespace stereonav::stereo
