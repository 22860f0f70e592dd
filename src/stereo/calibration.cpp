#include "stereonav/stereo/calibration.hpp"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "opencv_bridge.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/stereo/rectification.hpp"

namespace stereonav::stereo {
namespace {

using detail::asMat;
using detail::fromCv;
using detail::toCv;

std::optional<std::vector<cv::Point2f>> findCorners(const ImageU8& image, cv::Size pattern) {
  std::vector<cv::Point2f> corners;
  const cv::Mat m = asMat(image);
  if (!cv::findChessboardCorners(m, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  cv::cornerSubPix(m, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

}  // namespace

void ChessboardSpec::validate() const {
  requireThat(inner_cols >= 2 && inner_rows >= 2, "board", fmt::format("{}x{}", inner_cols, inner_rows),
              "at least 2x2 inner corners (e.g. 9x6)");
  requireThat(inner_cols != inner_rows, "board", fmt::format("{}x{}", inner_cols, inner_rows),
              "non-square (e.g. 9x6), so its orientation is unambiguous");
  requireThat(square_m > 0.0 && std::isfinite(square_m), "square size [m]", square_m, "> 0");
}

StereoCalibrationResult calibrateStereo(const std::vector<CalibrationPair>& pairs, const ChessboardSpec& board) {
  board.validate();
  if (pairs.empty()) throw Error("calibration: no image pairs given");
  const cv::Size pattern(board.inner_cols, board.inner_rows);
  const int w = pairs.front().left.width(), h = pairs.front().left.height();
  StereoCalibrationResult result;
  std::vector<std::vector<cv::Point2f>> corners_left, corners_right;
  for (const CalibrationPair& p : pairs) {
    if (p.left.width() != w || p.left.height() != h || !sameSize(p.left, p.right)) {
      throw Error(fmt::format("calibration pair '{}' is {}x{}/{}x{}: all images must be {}x{}", p.name,
                              p.left.width(), p.left.height(), p.right.width(), p.right.height(), w, h));
    }
    auto l = findCorners(p.left, pattern);
    auto r = l ? findCorners(p.right, pattern) : std::nullopt;
    if (l && r) {
      corners_left.push_back(std::move(*l));
      corners_right.push_back(std::move(*r));
      result.used.push_back(p.name);
    } else {
      result.rejected.push_back(p.name);
    }
  }
  if (result.used.size() < 3) {
    throw Error(fmt::format("calibration: a {}x{} chessboard was found in both views of only {} of {} pairs "
                            "(need 3): check --board (inner corners, e.g. 9x6) and the images",
                            board.inner_cols, board.inner_rows, result.used.size(), pairs.size()));
  }
  std::vector<cv::Point3f> board_points;
  for (int j = 0; j < board.inner_rows; ++j)
    for (int i = 0; i < board.inner_cols; ++i)
      board_points.emplace_back(static_cast<float>(i * board.square_m), static_cast<float>(j * board.square_m), 0.f);
  const std::vector<std::vector<cv::Point3f>> object(result.used.size(), board_points);
  const cv::Size size(w, h);

  cv::Mat M1, D1, M2, D2, R, T, E, F;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::calibrateCamera(object, corners_left, size, M1, D1, rvecs, tvecs);
  cv::calibrateCamera(object, corners_right, size, M2, D2, rvecs, tvecs);
  result.rms_px = cv::stereoCalibrate(object, corners_left, corners_right, M1, D1, M2, D2, size, R, T, E, F,
                                      cv::CALIB_USE_INTRINSIC_GUESS,
                                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6));

  StereoCalibration& c = result.calibration;
  c.width_px = w;
  c.height_px = h;
  fromCv(M1, c.M1);
  fromCv(M2, c.M2);
  fromCv(D1.reshape(1, static_cast<int>(D1.total())), c.D1);  // as a column
  fromCv(D2.reshape(1, static_cast<int>(D2.total())), c.D2);
  fromCv(R, c.R);
  fromCv(T.reshape(1, 3), c.T);
  c.rectification = computeRectification(c, w, h);

  // Epipolar check: corners mapped into the rectified views should share their row.
  const cv::Mat R1 = toCv(c.rectification->R1), R2 = toCv(c.rectification->R2);
  const cv::Mat P1 = toCv(c.rectification->P1), P2 = toCv(c.rectification->P2);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < corners_left.size(); ++i) {
    std::vector<cv::Point2f> ul, ur;
    cv::undistortPoints(corners_left[i], ul, M1, D1, R1, P1);
    cv::undistortPoints(corners_right[i], ur, M2, D2, R2, P2);
    for (std::size_t k = 0; k < ul.size(); ++k, ++n) sum += std::abs(ul[k].y - ur[k].y);
  }
  result.epipolar_error_px = sum / static_cast<double>(n);
  return result;
}

cv::Mat rectifiedSideBySide(const StereoCalibration& calibration, const ImageU8& left, const ImageU8& right) {
  const Rectifier rectifier(calibration, left.width(), left.height());
  const auto [l, r] = rectifier.rectify(left, right);
  cv::Mat both;
  cv::hconcat(asMat(l), asMat(r), both);
  cv::cvtColor(both, both, cv::COLOR_GRAY2BGR);
  for (int v = 10; v < both.rows; v += 20) cv::line(both, {0, v}, {both.cols - 1, v}, cv::Scalar(0, 255, 0), 1);
  return both;
}

}  // namespace stereonav::stereo
