// perception/pair_sync.hpp: whether a stereo pair's two images are of one moment.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/perception/pair_sync.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/world.hpp"
#include "test_support.hpp"

namespace stereonav::perception {
namespace {

/// The room's start, the mission's 30 degree tilt, the robot moved `forward_m` and turned `yaw_rad`.
sim::RenderedStereo renderRoom(double forward_m, double yaw_rad) {
  static const sim::World world = sim::loadWorld("room");
  sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  const double yaw = world.start.yaw_rad + yaw_rad;
  const Pose3 pose{.x_m = world.start.x_m + forward_m * std::cos(yaw), .y_m = world.start.y_m + forward_m * std::sin(yaw),
                   .yaw_rad = yaw};
  sim::RenderedStereo out;
  renderer.render(geometry::robotToWorld(pose) * geometry::cameraToRobot({}, 0.0, 0.5236), 7, out);
  return out;
}

TEST(PairSync, APairOfOneMomentIsInSync) {
  const sim::RenderedStereo pair = renderRoom(0.0, 0.0);
  const PairSyncCheck check = checkPairSync(pair.left, pair.right);
  EXPECT_GE(check.matched, 20) << check.describe();
  EXPECT_LE(check.offShare(), 0.1) << check.describe();
  EXPECT_FALSE(check.out_of_sync) << check.describe();
}

TEST(PairSync, ARightImageFromBeforeTheRobotDroveOrTurnedIsOutOfSync) {
  // The mission takes a pair every 0.2 s: a robot starting off drives 1 cm between two, and a
  // recovery turn at 0.5 rad/s turns it 6 degrees. 1 cm of driving or 3 degrees of turning is out of
  // sync. (At full speed, 6 cm, the near floor's patches change too much to match at min_score: such
  // a pair decides nothing.)
  const sim::RenderedStereo now = renderRoom(0.0, 0.0);
  const sim::RenderedStereo before_driving = renderRoom(-0.01, 0.0);
  const sim::RenderedStereo before_turning = renderRoom(0.0, -0.05);
  for (const sim::RenderedStereo* before : {&before_driving, &before_turning}) {
    const PairSyncCheck check = checkPairSync(now.left, before->right);
    EXPECT_TRUE(check.out_of_sync) << check.describe();
  }
}

TEST(PairSync, AShiftAlongTheRowsIsDisparityAndAShiftAcrossThemIsNot) {
  Rng rng(3);
  ImageU8 left(320, 240), along(320, 240), across(320, 240);
  for (auto& p : left.pixels()) p = static_cast<std::uint8_t>(rng.nextU64() & 0xFF);
  cv::Mat l(240, 320, CV_8UC1, left.data());
  cv::blur(l, l, cv::Size(3, 3));  // texture a patch can match (white noise has no structure at 9 px)
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      along.row(v)[u] = left.row(v)[std::min(319, u + 20)];                       // disparity 20 everywhere
      across.row(v)[u] = left.row(std::clamp(v - 3, 0, 239))[std::min(319, u + 20)];  // and 3 rows down
    }
  const PairSyncCheck in_sync = checkPairSync(left, along);
  EXPECT_GE(in_sync.matched, 40) << in_sync.describe();
  EXPECT_EQ(in_sync.off_row, 0) << in_sync.describe();
  EXPECT_FALSE(in_sync.out_of_sync);
  const PairSyncCheck off = checkPairSync(left, across);
  EXPECT_GE(off.matched, 40) << off.describe();
  EXPECT_EQ(off.off_row, off.matched) << off.describe();
  EXPECT_TRUE(off.out_of_sync);
}

TEST(PairSync, AFlatOrTinyPairDecidesNothingAndUnequalSizesAreAnError) {
  const ImageU8 flat(320, 240, 128);
  const PairSyncCheck check = checkPairSync(flat, flat);
  EXPECT_EQ(check.patches, 0);
  EXPECT_FALSE(check.out_of_sync);
  EXPECT_FALSE(checkPairSync(ImageU8(8, 8, 0), ImageU8(8, 8, 0)).out_of_sync);
  test::expectErrorMentioning([&] { checkPairSync(flat, ImageU8(160, 120, 0)); }, "the left image is 320x240, the right 160x120");
  PairSyncOptions bad;
  bad.window_px = 8;
  test::expectErrorMentioning([&] { bad.validate(); }, "pair_sync.window_px");
  bad = {};
  bad.off_row_px = 9;
  test::expectErrorMentioning([&] { bad.validate(); }, "pair_sync.off_row_px");
}

}  // namespace
}  // namespace stereonav::perception
