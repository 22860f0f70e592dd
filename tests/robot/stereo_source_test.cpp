// The OpenCV stereo sources on real images: KITTI's rectified sequence as files and as videos (a
// pair of files, one side-by-side file, two files out of step), OpenCV's raw chessboard pairs
// rectified with a calibration stereonav made from them; and the refusals.
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/calibration_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/robot/stereo_source.hpp"
#include "stereonav/stereo/calibration.hpp"
#include "test_support.hpp"

namespace stereonav::robot {
namespace {

namespace fs = std::filesystem;
constexpr const char* kKitti = "sequences/kitti_odometry_excerpt_a";

double meanAbsDiff(const ImageU8& a, const ImageU8& b) {
  return cv::norm(io::toMat(a), io::toMat(b), cv::NORM_L1) / static_cast<double>(a.width() * a.height());
}

/// `frames` KITTI pairs written as videos (MJPG): L.avi, R.avi at `fps_right`, and SBS.avi.
void writeVideos(const fs::path& data, const fs::path& out, int frames, double fps_right) {
  const cv::Size size(1226, 370);
  cv::VideoWriter l((out / "L.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, size, false);
  cv::VideoWriter r((out / "R.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps_right, size, false);
  cv::VideoWriter sbs((out / "SBS.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      cv::Size(2 * size.width, size.height), false);
  ASSERT_TRUE(l.isOpened() && r.isOpened() && sbs.isOpened()) << "OpenCV cannot write MJPG videos here";
  for (int i = 0; i < frames; ++i) {
    const std::string name = cv::format("%06d.png", i);
    const cv::Mat a = io::toMat(io::readGreyImage(data / "left" / name));
    const cv::Mat b = io::toMat(io::readGreyImage(data / "right" / name));
    l.write(a);
    r.write(b);
    cv::Mat both;
    cv::hconcat(a, b, both);
    sbs.write(both);
  }
}

TEST(StereoSource, ReadsKittisRectifiedSequenceWithItsGeometry) {
  STEREONAV_REQUIRE_SHARED_DATA(kKitti);
  auto source = openStereoSource("files:" + data_dir.string());
  int pairs = 0;
  while (auto f = source->grab(0)) {
    if (pairs == 7) {
      EXPECT_EQ(meanAbsDiff(f->left, io::readGreyImage(data_dir / "left/000007.png")), 0.0) << "the very pixels";
      EXPECT_EQ(meanAbsDiff(f->right, io::readGreyImage(data_dir / "right/000007.png")), 0.0);
      EXPECT_EQ(f->geometry.width_px, 1226);
      EXPECT_NEAR(f->geometry.focal_px, 707.0912, 1e-4);
      EXPECT_NEAR(f->geometry.baseline_m, 0.5372, 1e-3);
    }
    ++pairs;
  }
  EXPECT_EQ(pairs, 51);
  EXPECT_EQ(source->counters().pairs, 51);
  EXPECT_EQ(source->counters().failed, 1) << "the sequence's end";
}

TEST(StereoSource, ReadsAVideoPairAndASideBySideVideoAndDropsFramesOutOfStep) {
  STEREONAV_REQUIRE_SHARED_DATA(kKitti);
  const fs::path dir = test::freshTempDir("video");
  writeVideos(data_dir, dir, 6, 10.0);
  const StereoSourceOptions calib{.calib = (data_dir / "calib.txt").string(), .max_skew_s = 0.02};
  const ImageU8 left3 = io::readGreyImage(data_dir / "left/000003.png");
  const ImageU8 right3 = io::readGreyImage(data_dir / "right/000003.png");
  for (const std::string& spec :
       {"video:" + (dir / "L.avi").string() + "," + (dir / "R.avi").string(), "sbs:" + (dir / "SBS.avi").string()}) {
    auto source = openStereoSource(spec, calib);
    int pairs = 0;
    while (auto f = source->grab(0)) {
      if (pairs == 3) {  // JPEG-compressed frames: close, not equal
        EXPECT_LT(meanAbsDiff(f->left, left3), 3.0) << spec;
        EXPECT_LT(meanAbsDiff(f->right, right3), 3.0) << spec;
        EXPECT_GT(meanAbsDiff(f->left, right3), 5.0) << spec << ": left and right not swapped";
      }
      ++pairs;
    }
    EXPECT_EQ(pairs, 6) << spec;
    EXPECT_EQ(source->counters().dropped, 0) << spec;
  }
  // The right video at 5 fps: its frames are 200 ms apart, the left's 100 ms; after the first they
  // are not pairs.
  const fs::path slow = test::freshTempDir("slow");
  writeVideos(data_dir, slow, 6, 5.0);
  auto source = openStereoSource("video:" + (slow / "L.avi").string() + "," + (slow / "R.avi").string(), calib);
  for (int i = 0; i < 6; ++i) source->grab(0);
  EXPECT_GE(source->counters().dropped, 4);
  fs::remove_all(dir);
  fs::remove_all(slow);
}

TEST(StereoSource, RectifiesRawChessboardPairsWithTheirCalibration) {
  STEREONAV_REQUIRE_SHARED_DATA("calib/opencv_stereo_chessboard");
  std::vector<stereo::CalibrationPair> pairs;
  for (const char* id : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    pairs.push_back({id, io::readGreyImage(data_dir / (std::string("left") + id + ".jpg")),
                     io::readGreyImage(data_dir / (std::string("right") + id + ".jpg"))});
  }
  const fs::path dir = test::freshTempDir("chess");
  io::writeStereoCalibration(dir / "calib.yaml",
                             stereo::calibrateStereo(pairs, stereo::ChessboardSpec{9, 6, 0.025}).calibration);
  auto source =
      openStereoSource("files:" + (data_dir / "left%02d.jpg").string() + "," + (data_dir / "right%02d.jpg").string(),
                       StereoSourceOptions{.calib = (dir / "calib.yaml").string(), .max_skew_s = 0.02});
  int n = 0;
  double row_error_px = 0;
  int corners = 0;
  while (auto f = source->grab(0)) {
    ++n;
    // Rectified: a corner lies on the same row in both views.
    std::vector<cv::Point2f> cl, cr;
    if (!cv::findChessboardCorners(io::toMat(f->left), {9, 6}, cl) ||
        !cv::findChessboardCorners(io::toMat(f->right), {9, 6}, cr))
      continue;
    for (std::size_t i = 0; i < cl.size(); ++i) row_error_px += std::abs(cl[i].y - cr[i].y);
    corners += static_cast<int>(cl.size());
  }
  EXPECT_EQ(n, 9) << "left01..left09: the sequence ends at the missing left10";
  ASSERT_GT(corners, 54 * 5);
  EXPECT_LT(row_error_px / corners, 0.7) << "mean row difference of the corners [px]";
  std::cout << "rectified chessboards: the corners' rows differ by " << row_error_px / corners << " px on average over "
            << corners << " corners\n";
  fs::remove_all(dir);
}

TEST(StereoSource, RefusesWhatCannotBeOpenedOrDoesNotFit) {
  test::expectErrorMentioning([] { openStereoSource("v4l2:/dev/stereonav-no-video0,/dev/stereonav-no-video1"); },
                              "cannot open /dev/stereonav-no-video0");
  test::expectErrorMentioning([] { openStereoSource("video:only-one.avi"); }, "comma-separated");
  test::expectErrorMentioning([] { openStereoSource("files:/stereonav/no/such/dir"); }, "not a directory");
  test::expectErrorMentioning([] { openStereoSource("webcam:0"); }, "must be v4l2:, sbs:, video:, files: or sim:");
  test::expectErrorMentioning([] { openStereoSource("sim:/tmp/stereonav-nobody-serves.sock"); }, "nobody serves it");
  test::expectErrorMentioning([] { openStereoSource("files:x", StereoSourceOptions{.calib = "", .max_skew_s = 0}); },
                              "--max-skew");
  STEREONAV_REQUIRE_SHARED_DATA("calib/opencv_stereo_chessboard");
  const std::string chess =
      "files:" + (data_dir / "left%02d.jpg").string() + "," + (data_dir / "right%02d.jpg").string();
  test::expectErrorMentioning([&] { openStereoSource(chess); }, "give --calib");
  // A calibration made for 640x480 does not rectify KITTI's 1226x370.
  const fs::path kitti = test::sharedDataDir() / kKitti;
  if (!fs::exists(kitti)) GTEST_SKIP() << kitti << " absent";
  std::vector<stereo::CalibrationPair> pairs;
  for (const char* id : {"01", "02", "03", "04", "05", "06"}) {
    pairs.push_back({id, io::readGreyImage(data_dir / (std::string("left") + id + ".jpg")),
                     io::readGreyImage(data_dir / (std::string("right") + id + ".jpg"))});
  }
  const fs::path dir = test::freshTempDir("other");
  io::writeStereoCalibration(dir / "calib.yaml",
                             stereo::calibrateStereo(pairs, stereo::ChessboardSpec{9, 6, 0.025}).calibration);
  test::expectErrorMentioning(
      [&] {
        openStereoSource("files:" + kitti.string(),
                         StereoSourceOptions{.calib = (dir / "calib.yaml").string(), .max_skew_s = 0.02});
      },
      "calibration is for 640x480 images but the pair is 1226x370");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stereonav::robot
