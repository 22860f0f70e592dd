// eq. 10-11 round trips over many seeded trials (STYLE.md, after Ceres' rotation tests).
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/rng.hpp"
#include "stereonav/stereo/reprojection.hpp"

namespace stereonav::stereo {
namespace {

RectifiedGeometry bumblebee() { return RectifiedGeometry{640, 480, 492.8, 319.5, 239.5, 0.12, 0.0}; }

TEST(Reprojection, DepthIsBaselineTimesFocalOverDisparity) {
  const RectifiedGeometry g = bumblebee();
  EXPECT_DOUBLE_EQ(g.depthFromDisparity(59.136), 0.12 * 492.8 / 59.136);  // eq. 10: 1 m
  EXPECT_TRUE(std::isnan(g.depthFromDisparity(0.0)));
  EXPECT_TRUE(std::isnan(g.depthFromDisparity(-2.0)));
  RectifiedGeometry offset = g;
  offset.doffs_px = 10.0;  // Middlebury-style principal point offset
  EXPECT_DOUBLE_EQ(offset.depthFromDisparity(49.136), 1.0 * 0.12 * 492.8 / 59.136);
}

TEST(Reprojection, PointsRoundTripThroughPixels) {
  const RectifiedGeometry g = bumblebee();
  Rng rng(20261213);
  DisparityImage disparity(1, 1);
  for (int trial = 0; trial < 10000; ++trial) {
    const double z = rng.uniform(0.3, 20.0), x = rng.uniform(-1, 1) * z * 0.6, y = rng.uniform(-1, 1) * z * 0.45;
    const PixelDisparity p = projectPoint(x, y, z, g);
    ASSERT_NEAR(g.depthFromDisparity(p.disparity_px), z, 1e-9 * z) << "seed 20261213, trial " << trial;
    // eq. 11 from the pixel back to the point.
    EXPECT_NEAR(z * (p.u_px - g.cx_px) / g.focal_px, x, 1e-9 * z);
    EXPECT_NEAR(z * (p.v_px - g.cy_px) / g.focal_px, y, 1e-9 * z);
  }
}

TEST(Reprojection, CloudHasOnePointPerValidPixelInTheCameraFrame) {
  const RectifiedGeometry g{8, 6, 100.0, 3.5, 2.5, 0.1, 0.0};
  DisparityImage d(8, 6, std::nanf(""));
  d(0, 0) = 10.0f;  // z = 1 m, up-left of the principal point
  d(7, 5) = 20.0f;  // z = 0.5 m, down-right
  d(4, 3) = 0.0f;   // infinitely far: dropped
  ImageRgb8 colour(8, 6, Rgb8{1, 2, 3});
  const CameraPointCloud cloud = reprojectToPoints(d, g, &colour);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_FLOAT_EQ(cloud[0].z_m, 1.0f);
  EXPECT_FLOAT_EQ(cloud[0].x_m, -0.035f);  // x right, y down
  EXPECT_FLOAT_EQ(cloud[0].y_m, -0.025f);
  EXPECT_FLOAT_EQ(cloud[1].z_m, 0.5f);
  EXPECT_FLOAT_EQ(cloud[1].x_m, 0.5f * 3.5f / 100.0f);
  EXPECT_EQ(cloud[1].colour, (Rgb8{1, 2, 3}));
  const DepthImage depth = depthFromDisparity(d, g);
  EXPECT_FLOAT_EQ(depth(7, 5), 0.5f);
  EXPECT_TRUE(std::isnan(depth(1, 1)));
  EXPECT_TRUE(std::isnan(depth(4, 3)));
}

}  // namespace
}  // namespace stereonav::stereo
