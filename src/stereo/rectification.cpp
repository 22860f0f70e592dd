#include "stereonav/stereo/rectification.hpp"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "opencv_bridge.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::stereo {
using detail::asMat;
using detail::fromCv;
using detail::toCv;

StereoCalibration::Rectification computeRectification(const StereoCalibration& c, int width_px, int height_px) {
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(toCv(c.M1), toCv(c.D1), toCv(c.M2), toCv(c.D2), cv::Size(width_px, height_px), toCv(c.R),
                    toCv(c.T), R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  StereoCalibration::Rectification r;
  fromCv(R1, r.R1);
  fromCv(R2, r.R2);
  fromCv(P1, r.P1);
  fromCv(P2, r.P2);
  fromCv(Q, r.Q);
  return r;
}

Rectifier::Rectifier(const StereoCalibration& c, int width_px, int height_px) {
  if (c.width_px > 0 && (c.width_px != width_px || c.height_px != height_px)) {
    throw Error(fmt::format("calibration is for {}x{} images but the pair is {}x{}: calibrate at this resolution",
                            c.width_px, c.height_px, width_px, height_px));
  }
  const auto inside = [&](const Eigen::Matrix3d& m) {
    return m(0, 2) > 0 && m(0, 2) < width_px && m(1, 2) > 0 && m(1, 2) < height_px;
  };
  if (!inside(c.M1) || !inside(c.M2)) {
    throw Error(fmt::format("calibration's principal point ({:.1f}, {:.1f}) lies outside the {}x{} image: "
                            "it was made for another image size",
                            c.M1(0, 2), c.M1(1, 2), width_px, height_px));
  }
  rectification_ = c.rectification ? *c.rectification : computeRectification(c, width_px, height_px);
  const auto& P1 = rectification_.P1;
  const auto& P2 = rectification_.P2;
  if (std::abs(P2(1, 3)) > std::abs(P2(0, 3))) {
    throw Error("calibration describes a vertical stereo pair: stereonav needs a horizontal (left/right) pair");
  }
  geometry_.width_px = width_px;
  geometry_.height_px = height_px;
  geometry_.focal_px = P1(0, 0);
  geometry_.cx_px = P1(0, 2);
  geometry_.cy_px = P1(1, 2);
  geometry_.baseline_m = -P2(0, 3) / P2(0, 0);
  geometry_.doffs_px = P2(0, 2) - P1(0, 2);
  if (!(geometry_.baseline_m > 0.0)) {
    throw Error(fmt::format("calibration gives baseline {:.4f} m: the left image must be the left camera "
                            "(swap LEFT and RIGHT?)",
                            geometry_.baseline_m));
  }
  const cv::Size size(width_px, height_px);
  cv::initUndistortRectifyMap(toCv(c.M1), toCv(c.D1), toCv(rectification_.R1), toCv(P1), size, CV_32FC1,
                              map_left_x_, map_left_y_);
  cv::initUndistortRectifyMap(toCv(c.M2), toCv(c.D2), toCv(rectification_.R2), toCv(P2), size, CV_32FC1,
                              map_right_x_, map_right_y_);
}

std::pair<ImageU8, ImageU8> Rectifier::rectify(const ImageU8& left, const ImageU8& right) const {
  cv::Mat l, r;  // remap only reads its source: a view of the pixels will do
  cv::remap(asMat(left), l, map_left_x_, map_left_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(asMat(right), r, map_right_x_, map_right_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  ImageU8 lo(l.cols, l.rows), ro(r.cols, r.rows);
  for (int v = 0; v < l.rows; ++v) {
    std::copy_n(l.ptr<std::uint8_t>(v), l.cols, lo.row(v));
    std::copy_n(r.ptr<std::uint8_t>(v), r.cols, ro.row(v));
  }
  return {std::move(lo), std::move(ro)};
}

ImageRgb8 Rectifier::rectifyLeft(const ImageRgb8& left) const {
  cv::Mat src(left.height(), left.width(), CV_8UC3, const_cast<Rgb8*>(left.data()));
  cv::Mat dst;
  cv::remap(src, dst, map_left_x_, map_left_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  ImageRgb8 out(dst.cols, dst.rows);
  for (int v = 0; v < dst.rows; ++v) std::copy_n(dst.ptr<Rgb8>(v), dst.cols, out.row(v));
  return out;
}

}  // namespace stereonav::stereo
