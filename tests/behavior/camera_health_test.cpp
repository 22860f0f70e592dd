// perception/camera_health.hpp: which stereo images show the robot nothing (flat or washed out).
#include <gtest/gtest.h>

#include "stereonav/perception/camera_health.hpp"
#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::perception {
namespace {

ImageU8 filled(int w, int h, auto grey) {
  ImageU8 image(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) image.row(v)[u] = static_cast<std::uint8_t>(grey(u, v));
  return image;
}

TEST(CameraHealth, AFlatOrWashedOutImageSeesNothingAndAScenesImageDoes) {
  const ImageU8 ramp = filled(64, 48, [](int u, int) { return 60 + 2 * u; });
  EXPECT_TRUE(imageSeesSomething(ramp, 2.0, 0.5));
  EXPECT_DOUBLE_EQ(saturatedShare(ramp), 0.0);
  EXPECT_FALSE(imageSeesSomething(filled(64, 48, [](int, int) { return 0; }), 2.0, 0.5));  // black
  // Three quarters clipped white, the rest still textured: its spread is large, yet it is washed out.
  const ImageU8 washed = filled(64, 48, [](int u, int v) { return u < 48 ? 255 : (u * 37 + v * 11) % 200; });
  EXPECT_GT(greySpread(washed), 50.0);
  EXPECT_NEAR(saturatedShare(washed), 0.75, 0.01);
  EXPECT_FALSE(imageSeesSomething(washed, 2.0, 0.5));
  EXPECT_TRUE(imageSeesSomething(washed, 2.0, 1.0));  // 1 = never washed out
  EXPECT_DOUBLE_EQ(saturatedShare(ImageU8()), 0.0);
}

TEST(CameraHealth, TheSimulatorsRoomSeesSomethingUntilAnOverexposureFaultWashesItOut) {
  // The room from its start, the mission's 30 degree tilt: nothing clipped. The fault matrix's
  // overexposure (gain 4) clips about 97 % of it, while its spread (about 11 levels) still passes
  // the flat-image test alone.
  const sim::World world = sim::loadWorld("room");
  sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  sim::RenderedStereo out;
  const Pose3 start{.x_m = world.start.x_m, .y_m = world.start.y_m, .yaw_rad = world.start.yaw_rad};
  renderer.render(geometry::robotToWorld(start) * geometry::cameraToRobot({}, 0.0, 0.5236), 1, out);
  EXPECT_TRUE(imageSeesSomething(out.left, 2.0, 0.5));
  EXPECT_LT(saturatedShare(out.left), 0.01);
  ImageU8 over = out.left;
  for (int v = 0; v < over.height(); ++v)
    for (int u = 0; u < over.width(); ++u) over.row(v)[u] = static_cast<std::uint8_t>(std::min(255, 4 * over.row(v)[u]));
  EXPECT_GT(greySpread(over), 2.0);
  EXPECT_GT(saturatedShare(over), 0.9);
  EXPECT_FALSE(imageSeesSomething(over, 2.0, 0.5));
}

}  // namespace
}  // namespace stereonav::perception
