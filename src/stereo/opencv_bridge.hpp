#pragma once
// Private to the stereo module: stereonav images and Eigen matrices as OpenCV sees them.
#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "stereonav/core/image.hpp"

namespace stereonav::stereo::detail {

/// A view of the pixels, no copy, for OpenCV calls that only read their input.
inline cv::Mat asMat(const ImageU8& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC1, const_cast<std::uint8_t*>(image.data()));
}

template <typename Derived>
cv::Mat toCv(const Eigen::MatrixBase<Derived>& m) {
  cv::Mat out;
  cv::eigen2cv(Eigen::MatrixXd(m), out);
  return out;
}

/// Resizes `out` where it can (dynamic vectors: distortion coefficients).
template <typename Derived>
void fromCv(const cv::Mat& m, Eigen::PlainObjectBase<Derived>& out) {
  Eigen::MatrixXd tmp;
  cv::cv2eigen(m, tmp);
  out = tmp;
}

}  // namespace stereonav::stereo::detail
