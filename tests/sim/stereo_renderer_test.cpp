#include <cmath>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::sim {
namespace {

/// The camera at (x, y, z) looking along world +x (camera z), level.
geometry::Transform lookingEast(double x, double y, double z) {
  geometry::Transform t = geometry::Transform::Identity();
  t.linear() << 0, 0, 1,  //
      -1, 0, 0,           //
      0, -1, 0;
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

TEST(StereoRenderer, BoxFaceAtKnownDistanceHasTheDisparityOfEquation10) {
  const World w = parseWorld(
      "bounds: [0, -3, 8, 3]\nstart: {x: 0.5, y: 0}\ngoal: {x: 7, y: 2}\n"
      "objects:\n  - box: {center: [3.25, 0], size: [0.5, 1.2, 1.2], material: fabric}\n",
      "t");
  const RenderedStereo r = StereoRenderer(w, StereoCameraModel{}).render(lookingEast(0.5, 0.0, 0.5), 3);
  // The face at x = 3.0 is 2.5 m ahead: d = B f / z.
  const double expected = r.geometry.baseline_m * r.geometry.focal_px / 2.5;
  const int u = r.geometry.width_px / 2, v = r.geometry.height_px / 2;
  EXPECT_NEAR(r.depth(u, v), 2.5, 1e-6);
  EXPECT_NEAR(r.disparity(u, v), expected, 1e-4);
  // The images agree with it: the matcher finds that disparity on the face, within 0.5 px.
  stereo::SadMatcher matcher(stereo::SadMatcherOptions{.num_disparities = 64});
  const DisparityImage d = matcher.compute(r.left, r.right);
  int checked = 0;
  for (int dv = -40; dv <= 40; dv += 5)
    for (int du = -40; du <= 40; du += 5) {
      const float e = d(u + du, v + dv);
      if (std::isnan(e)) continue;
      ++checked;
      EXPECT_NEAR(e, expected, 0.5) << "at (" << u + du << ", " << v + dv << ")";
    }
  EXPECT_GT(checked, 250);
}

TEST(StereoRenderer, IndependentSgbmAgreesWithTheGroundTruth) {
  const World w = loadWorld("room");
  const Pose3 robot{w.start.x_m, w.start.y_m, 0.05, w.start.yaw_rad, 0, 0};
  const geometry::Transform cam = geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, degToRad(10));
  const RenderedStereo r = StereoRenderer(w, StereoCameraModel{}).render(cam, 1);
  const cv::Mat l(r.left.height(), r.left.width(), CV_8UC1, const_cast<std::uint8_t*>(r.left.data()));
  const cv::Mat rr(r.right.height(), r.right.width(), CV_8UC1, const_cast<std::uint8_t*>(r.right.data()));
  auto sgbm = cv::StereoSGBM::create(0, 96, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2);
  cv::Mat disp16;
  sgbm->compute(l, rr, disp16);
  DisparityImage sg(r.left.width(), r.left.height());
  for (int v = 0; v < disp16.rows; ++v)
    for (int u = 0; u < disp16.cols; ++u) {
      const short s = disp16.at<short>(v, u);
      sg(u, v) = s < 0 ? std::nanf("") : s / 16.0f;
    }
  // Over the pixels SGBM matched (it leaves weakly textured paint and the left border empty).
  DisparityImage truth = r.disparity;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (std::isnan(sg.data()[i])) truth.data()[i] = std::nanf("");
  const auto m = stereo::evaluateDisparity(sg, truth);
  EXPECT_GT(m.evaluated_pixels, static_cast<long long>(r.disparity.size() / 2)) << "SGBM matched too little";
  EXPECT_LE(m.badAt(2.0), 0.10);
  std::cout << "SGBM on the rendered room: bad-2px " << 100 * m.badAt(2.0) << " % over the " << m.evaluated_pixels
            << " pixels it matched (" << 100.0 * m.evaluated_pixels / r.disparity.size() << " % of the image)\n";
}

TEST(StereoRenderer, AWallReachingBehindTheCameraIsStillDrawn) {
  // A tall wall 0.3 m ahead of a camera tilted 30 degrees down: its top corners lie behind the image
  // plane, so its projected bounds are infinite (they once reached an int cast and culled it).
  const World w = parseWorld("bounds: [0, 0, 6, 4]\nstart: {x: 0.5, y: 2}\ngoal: {x: 5, y: 2}\nobjects:\n"
                             "  - wall: {from: [2.0, 1.0], to: [2.0, 3.0], thickness: 0.1, height: 1.0}\n",
                             "near wall");
  const Pose3 robot{1.55, 2.0, 0.05, 0.0, 0.0, 0.0};
  const auto cam = geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, degToRad(30));
  const RenderedStereo r = StereoRenderer(w, StereoCameraModel{}).render(cam, 1);
  // The bottom row's ray meets the wall's face (x = 1.95) 0.30 m ahead of the camera, 6 cm up: depth
  // 0.48 m; the floor it would otherwise meet lies at 0.54 m.
  const RectifiedGeometry& g = r.geometry;
  const double below = degToRad(30) + std::atan(g.cy_px / g.focal_px);  // the bottom row below the horizon
  const Eigen::Vector3d c = cam.translation();
  const double slant = (1.95 - c.x()) / std::cos(below);
  EXPECT_NEAR(r.depth(320, g.height_px - 1), slant * std::cos(std::atan(g.cy_px / g.focal_px)), 0.01);
}

TEST(StereoRenderer, ColourOnlyWhenAskedAndTheGreyPairIsTheSame) {
  const World w = loadWorld("room");
  const auto grey = StereoRenderer(w, StereoCameraModel{}).render(lookingEast(1.0, 1.0, 0.5), 4);
  const auto colour = StereoRenderer(w, StereoCameraModel{}, RenderOptions{.colour = true}).render(lookingEast(1.0, 1.0, 0.5), 4);
  EXPECT_EQ(grey.left_colour.size(), 0u);
  ASSERT_EQ(colour.left_colour.width(), grey.left.width());
  EXPECT_EQ(colour.left, grey.left);  // the navigation stack sees the same images either way
  EXPECT_EQ(colour.right, grey.right);
  int tinted = 0;  // the floor is concrete, the walls paint: not every pixel grey
  for (const Rgb8& p : colour.left_colour.pixels()) tinted += p.r != p.b;
  EXPECT_GT(tinted, static_cast<int>(colour.left_colour.size() / 4));
}

TEST(StereoRenderer, SameSeedSameImages) {
  const World w = loadWorld("table_ramp");
  const StereoRenderer renderer(w, StereoCameraModel{});
  const auto a = renderer.render(lookingEast(1.0, 3.0, 0.5), 9), b = renderer.render(lookingEast(1.0, 3.0, 0.5), 9);
  const auto c = renderer.render(lookingEast(1.0, 3.0, 0.5), 10);
  EXPECT_EQ(a.left, b.left);
  EXPECT_EQ(a.right, b.right);
  EXPECT_NE(a.left, c.left);  // other sensor noise
  // The noise model: two renders differ by two independent N(0, sigma) samples per pixel (where
  // neither clips), so the difference has standard deviation sigma * sqrt(2).
  double sum = 0, sq = 0;
  long long n = 0;
  for (std::size_t i = 0; i < a.left.size(); ++i) {
    const int x = a.left.data()[i], y = c.left.data()[i];
    if (x < 10 || x > 245 || y < 10 || y > 245) continue;
    sum += x - y;
    sq += static_cast<double>(x - y) * (x - y);
    ++n;
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(sd, StereoCameraModel{}.noise_sigma * std::sqrt(2.0), 0.15);  // + rounding to grey levels
}

}  // namespace
}  // namespace stereonav::sim
