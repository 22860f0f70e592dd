// vo-eval on a rendered sequence written in KITTI's layout, its motion known: the reader, the chaining
// of keyframes, the errors and the files, end to end.
#include "stereonav/eval/vo_eval.hpp"

#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "test_support.hpp"

namespace stereonav::eval {
namespace {

namespace fs = std::filesystem;

/// `frames` pairs of the robot driving `step_m` a frame while turning `turn_deg` a frame through
/// `world`, its camera level (no tilt), as KITTI's files: left/ right/ calib.txt poses.txt.
fs::path renderSequence(const std::string& name, const std::string& world_name, int frames, double step_m,
                        double turn_deg) {
  const fs::path dir = test::freshTempDir(name);
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  const sim::World world = sim::loadWorld(world_name);
  const sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  const geometry::Transform mount = geometry::cameraToRobot({}, 0.0, 0.0);
  Pose2 robot = world.start;
  geometry::Transform camera0;
  std::ofstream poses(dir / "poses.txt");
  RectifiedGeometry g;
  for (int i = 0; i < frames; ++i) {
    const geometry::Transform camera =
        geometry::robotToWorld(Pose3{robot.x_m, robot.y_m, 0.05, robot.yaw_rad, 0, 0}) * mount;
    if (i == 0) camera0 = camera;
    const sim::RenderedStereo r = renderer.render(camera, 1 + static_cast<std::uint64_t>(i));
    g = r.geometry;
    io::writePng(dir / "left" / fmt::format("{:06d}.png", i), r.left);
    io::writePng(dir / "right" / fmt::format("{:06d}.png", i), r.right);
    const Eigen::Matrix4d p = (camera0.inverse() * camera).matrix();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col)
        poses << fmt::format("{:.9e}{}", p(row, col), row == 2 && col == 3 ? "\n" : " ");
    robot.x_m += step_m * std::cos(robot.yaw_rad + 0.5 * degToRad(turn_deg));
    robot.y_m += step_m * std::sin(robot.yaw_rad + 0.5 * degToRad(turn_deg));
    robot.yaw_rad += degToRad(turn_deg);
  }
  std::ofstream(dir / "calib.txt") << fmt::format(
      "P0: {0} 0 {1} 0 0 {0} {2} 0 0 0 1 0\nP1: {0} 0 {1} {3} 0 {0} {2} 0 0 0 1 0\n", g.focal_px, g.cx_px, g.cy_px,
      -g.focal_px * g.baseline_m);
  return dir;
}

TEST(VoEval, FollowsARenderedDriveWithAKnownTurnUnseeded) {
  const fs::path seq = renderSequence("vo_eval_seq", "hall", 16, 0.12, 2.0);
  const fs::path out = test::freshTempDir("vo_eval_out");
  int progress_calls = 0;
  const VoEvalSummary s = runVoEval(seq, VoEvalOptions{}, out, [&](int done, int total) {
    EXPECT_EQ(total, 16);
    EXPECT_EQ(done, ++progress_calls);
  });
  EXPECT_EQ(progress_calls, 16);
  EXPECT_EQ(s.frames, 16);
  EXPECT_EQ(s.placed, 16);
  EXPECT_NEAR(s.distance_m, 15 * 0.12, 0.05);         // the left camera's path: 6 cm left of the turning centre
  EXPECT_LT(std::abs(s.end_heading_error_deg), 0.3);  // of a 30 degree turn
  EXPECT_LT(s.end_translation_pct, 3.0);
  ASSERT_EQ(s.windows.size(), 3u);
  EXPECT_EQ(s.windows[0].windows, 6);  // 16 frames: starts 0..5 for windows of 10
  EXPECT_EQ(s.windows[2].windows, 0);  // none of 40
  for (const char* f : {"frames.csv", "summary.json", "tracks.png"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream csv(out / "frames.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 17);

  // The robot's case: seeded by noisy encoders, from frame 4 on.
  VoEvalOptions seeded;
  seeded.encoder_noise = 0.05;
  seeded.first_frame = 4;
  const VoEvalSummary t = runVoEval(seq, seeded, out);
  EXPECT_EQ(t.frames, 12);
  EXPECT_EQ(t.placed, 12);
  EXPECT_LT(std::abs(t.end_heading_error_deg), 0.3);
}

TEST(VoEval, RefusesBadOptions) {
  const fs::path seq = renderSequence("vo_eval_short", "room", 2, 0.05, 0.0);
  const fs::path out = test::freshTempDir("vo_eval_bad");
  VoEvalOptions late;
  late.first_frame = 1;
  test::expectErrorMentioning([&] { runVoEval(seq, late, out); }, "--first-frame 1: the sequence has 2 frames");
  VoEvalOptions noisy;
  noisy.encoder_noise = -1;
  test::expectErrorMentioning([&] { runVoEval(seq, noisy, out); }, "--encoder-noise -1");
  test::expectErrorMentioning([&] { runVoEval(seq / "nothing", {}, out); }, "no such sequence directory");
}

}  // namespace
}  // namespace stereonav::eval
