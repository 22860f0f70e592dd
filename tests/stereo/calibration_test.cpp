// Stereo calibration on OpenCV's own chessboard pairs (../shared/data/calib), against the procedure
// of OpenCV's samples/cpp/stereo_calib.cpp run here on the same images.
#include <filesystem>
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/calibration.hpp"
#include "stereonav/stereo/rectification.hpp"
#include "test_support.hpp"

namespace stereonav::stereo {
namespace {

std::vector<CalibrationPair> loadPairs(const std::filesystem::path& dir) {
  std::vector<CalibrationPair> pairs;
  for (const char* id : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    pairs.push_back({id, io::readGreyImage(dir / (std::string("left") + id + ".jpg")),
                     io::readGreyImage(dir / (std::string("right") + id + ".jpg"))});
  }
  return pairs;
}

struct OpenCvReference {
  double sample_rms;    ///< samples/cpp/stereo_calib.cpp's model (same focal, rational, ...)
  double standard_rms;  ///< cv::calibrateCamera per camera (default model), then cv::stereoCalibrate, intrinsics fixed
};

/// OpenCV's stereo_calib sample: its corner detection, its stereoCalibrate flags; and OpenCV's
/// standard two-step calibration on the same corners.
OpenCvReference opencvReference(const std::vector<CalibrationPair>& pairs) {
  const cv::Size board(9, 6);
  std::vector<std::vector<cv::Point2f>> pl, pr;
  for (const auto& p : pairs) {
    std::vector<cv::Point2f> cl, cr;
    const cv::Mat l = io::toMat(p.left), r = io::toMat(p.right);
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
    if (!cv::findChessboardCorners(l, board, cl, flags) || !cv::findChessboardCorners(r, board, cr, flags)) continue;
    const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
    cv::cornerSubPix(l, cl, cv::Size(11, 11), cv::Size(-1, -1), crit);
    cv::cornerSubPix(r, cr, cv::Size(11, 11), cv::Size(-1, -1), crit);
    pl.push_back(cl);
    pr.push_back(cr);
  }
  std::vector<cv::Point3f> obj;
  for (int j = 0; j < board.height; ++j)
    for (int i = 0; i < board.width; ++i) obj.emplace_back(static_cast<float>(i), static_cast<float>(j), 0.f);
  const std::vector<std::vector<cv::Point3f>> objects(pl.size(), obj);
  const cv::Size size(pairs.front().left.width(), pairs.front().left.height());
  cv::Mat M1 = cv::initCameraMatrix2D(objects, pl, size, 0), M2 = cv::initCameraMatrix2D(objects, pr, size, 0);
  cv::Mat D1, D2, R, T, E, F;
  OpenCvReference ref{};
  ref.sample_rms = cv::stereoCalibrate(
      objects, pl, pr, M1, D1, M2, D2, size, R, T, E, F,
      cv::CALIB_FIX_ASPECT_RATIO + cv::CALIB_ZERO_TANGENT_DIST + cv::CALIB_USE_INTRINSIC_GUESS +
          cv::CALIB_SAME_FOCAL_LENGTH + cv::CALIB_RATIONAL_MODEL + cv::CALIB_FIX_K3 + cv::CALIB_FIX_K4 +
          cv::CALIB_FIX_K5,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  cv::Mat S1, S2, E1, E2;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(objects, pl, size, S1, E1, rv, tv);
  cv::calibrateCamera(objects, pr, size, S2, E2, rv, tv);
  ref.standard_rms = cv::stereoCalibrate(objects, pl, pr, S1, E1, S2, E2, size, R, T, E, F, cv::CALIB_FIX_INTRINSIC);
  return ref;
}

TEST(StereoCalibration, MatchesOpenCvSampleOnItsChessboards) {
  STEREONAV_REQUIRE_SHARED_DATA("calib/opencv_stereo_chessboard");
  const auto pairs = loadPairs(data_dir);
  const StereoCalibrationResult result = calibrateStereo(pairs, ChessboardSpec{9, 6, 0.025});
  EXPECT_EQ(result.used.size(), 13u);
  const OpenCvReference ref = opencvReference(pairs);
  EXPECT_NEAR(result.rms_px, ref.standard_rms, 0.1)
      << "stereonav " << result.rms_px << " px, OpenCV two-step " << ref.standard_rms;
  // stereonav refines all intrinsics jointly with the extrinsics (the sample constrains them): no worse.
  EXPECT_LE(result.rms_px, ref.sample_rms) << "OpenCV sample " << ref.sample_rms;
  std::cout << "RMS: stereonav " << result.rms_px << " px, OpenCV two-step " << ref.standard_rms
            << " px, OpenCV stereo_calib sample " << ref.sample_rms << " px\n";
  EXPECT_LT(result.epipolar_error_px, 0.5);
  // A plausible rig: positive baseline along x, focal near the sample's (~530 px for these images).
  EXPECT_LT(result.calibration.T.x(), 0.0);  // the right camera sits at +x, so T (left -> right) points to -x
  EXPECT_NEAR(result.calibration.M1(0, 0), 535.0, 40.0);
  const Rectifier rectifier(result.calibration, 640, 480);
  EXPECT_GT(rectifier.geometry().baseline_m, 0.0);
  EXPECT_THROW(Rectifier(result.calibration, 320, 240), Error);
}

TEST(StereoCalibration, ReportsABoardNeverFound) {
  STEREONAV_REQUIRE_SHARED_DATA("stereo/middlebury2001/tsukuba");
  const ImageU8 l = io::readGreyImage(data_dir / "left.png"), r = io::readGreyImage(data_dir / "right.png");
  const std::vector<CalibrationPair> pairs(3, CalibrationPair{"tsukuba", l, r});
  try {
    calibrateStereo(pairs, ChessboardSpec{9, 6, 0.025});
    FAIL() << "no chessboard in tsukuba";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("found in both views of only 0 of 3 pairs"), std::string::npos) << e.what();
  }
}

TEST(StereoCalibration, RejectsANonsenseBoard) {
  EXPECT_THROW(calibrateStereo({}, ChessboardSpec{1, 6, 0.025}), Error);
  EXPECT_THROW(calibrateStereo({}, ChessboardSpec{9, 6, -1.0}), Error);
  EXPECT_THROW(calibrateStereo({}, ChessboardSpec{9, 6, 0.025}), Error);
}

}  // namespace
}  // namespace stereonav::stereo
