// KITTI's files: calib.txt with and without labels, poses.txt, a sequence's folders, and their errors.
#include "stereonav/io/kitti.hpp"

#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "stereonav/io/image_io.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

constexpr const char* kP0 = "700 0 320 0 0 700 240 0 0 0 1 0";
constexpr const char* kP1 = "700 0 320 -350 0 700 240 0 0 0 1 0";  // baseline 0.5 m
constexpr const char* kIdentity = "1 0 0 0 0 1 0 0 0 0 1 0";
constexpr const char* kForward = "1 0 0 0 0 1 0 0 0 0 1 1.5";

/// A sequence of `pairs` tiny pairs with `poses` rows.
fs::path sequence(const std::string& name, int pairs, int poses, bool final_newline = true) {
  const fs::path dir = test::freshTempDir(name);
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  for (int i = 0; i < pairs; ++i) {
    const std::string file = fmt::format("{:06d}.png", i);
    writePng(dir / "left" / file, test::randomImage(64, 48, 1 + i));
    writePng(dir / "right" / file, test::randomImage(64, 48, 100 + i));
  }
  write(dir / "calib.txt", fmt::format("P0: {}\nP1: {}\n", kP0, kP1));
  std::string rows;
  for (int i = 0; i < poses; ++i)
    rows += std::string(i % 2 ? kForward : kIdentity) + (i + 1 < poses || final_newline ? "\n" : "");
  write(dir / "poses.txt", rows);
  return dir;
}

TEST(Kitti, ReadsCalibrationWithAndWithoutRowLabels) {
  const fs::path dir = test::freshTempDir("kitti_calib");
  write(dir / "labelled.txt", fmt::format("P0: {}\nP1: {}\nP2: {}\nTr: {}\n", kP0, kP1, kP0, kIdentity));
  write(dir / "bare.txt", fmt::format("{}\n{}\n", kP0, kP1));
  for (const char* file : {"labelled.txt", "bare.txt"}) {
    const RectifiedGeometry g = readKittiCalibration(dir / file, 640, 480);
    EXPECT_DOUBLE_EQ(g.focal_px, 700.0) << file;
    EXPECT_DOUBLE_EQ(g.cx_px, 320.0) << file;
    EXPECT_DOUBLE_EQ(g.cy_px, 240.0) << file;
    EXPECT_DOUBLE_EQ(g.baseline_m, 0.5) << file;
  }
  write(dir / "short.txt", fmt::format("P0: {}\nP1: 700 0 320\n", kP0));
  test::expectErrorMentioning([&] { readKittiCalibration(dir / "short.txt", 640, 480); },
                              "short.txt:2: row P1 needs 12 numbers");
  write(dir / "one.txt", fmt::format("P0: {}\n", kP0));
  test::expectErrorMentioning([&] { readKittiCalibration(dir / "one.txt", 640, 480); }, "no row P1");
}

TEST(Kitti, ReadsPosesWithOrWithoutAFinalNewline) {
  for (const bool newline : {true, false}) {
    const fs::path dir = sequence(newline ? "kitti_poses_nl" : "kitti_poses_no_nl", 0, 3, newline);
    const std::vector<Eigen::Isometry3d> poses = readKittiPoses(dir / "poses.txt");
    ASSERT_EQ(poses.size(), 3u) << newline;
    EXPECT_DOUBLE_EQ(poses[1].translation().z(), 1.5);
    EXPECT_TRUE(poses[2].isApprox(Eigen::Isometry3d::Identity()));
  }
  const fs::path dir = test::freshTempDir("kitti_bad_poses");
  write(dir / "eleven.txt", fmt::format("{}\n1 0 0 0 0 1 0 0 0 0 1\n", kIdentity));
  test::expectErrorMentioning([&] { readKittiPoses(dir / "eleven.txt"); }, "eleven.txt:2: a pose needs 12 numbers");
  write(dir / "scaled.txt", "2 0 0 0 0 2 0 0 0 0 2 0\n");
  test::expectErrorMentioning([&] { readKittiPoses(dir / "scaled.txt"); },
                              "scaled.txt:1: the pose's 3x3 part is not a rotation");
  write(dir / "nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  test::expectErrorMentioning([&] { readKittiPoses(dir / "nan.txt"); }, "nan.txt:1:");
}

TEST(Kitti, OpensASequenceAndRefusesOneWhoseFilesDisagree) {
  const KittiSequence s = openKittiSequence(sequence("kitti_good", 3, 3), /*require_poses=*/true);
  ASSERT_EQ(s.left.size(), 3u);
  EXPECT_EQ(s.right[2].filename(), "000002.png");
  EXPECT_EQ(s.geometry.width_px, 64);
  EXPECT_EQ(s.geometry.height_px, 48);
  EXPECT_DOUBLE_EQ(s.times_s[2], 0.2);  // no times.txt: 10 Hz
  ASSERT_EQ(s.poses.size(), 3u);

  test::expectErrorMentioning([&] { openKittiSequence(sequence("kitti_count", 3, 2), true); },
                              "poses.txt: 2 poses for 3 image pairs");
  const fs::path missing = sequence("kitti_missing_right", 3, 3);
  fs::remove(missing / "right" / "000001.png");
  test::expectErrorMentioning([&] { openKittiSequence(missing, true); },
                              "000001.png: missing; every left image needs its right");
  const fs::path no_poses = sequence("kitti_no_poses", 2, 0);
  fs::remove(no_poses / "poses.txt");
  test::expectErrorMentioning([&] { openKittiSequence(no_poses, true); }, "poses.txt: missing");
  EXPECT_TRUE(openKittiSequence(no_poses, false).poses.empty());
  test::expectErrorMentioning([&] { openKittiSequence("/stereonav/no/such/sequence", true); },
                              "no such sequence directory");
  const fs::path times = sequence("kitti_times", 2, 2);
  write(times / "times.txt", "0.0\n0.0\n");
  test::expectErrorMentioning([&] { openKittiSequence(times, true); }, "times must be finite and increasing");
}

}  // namespace
}  // namespace stereonav::io
