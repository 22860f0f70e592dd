#include "stereonav/io/calibration_io.hpp"

#include <string>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "opencv_storage.hpp"

namespace stereonav::io {
namespace {

cv::Mat readNode(const cv::FileStorage& fs, const std::string& file, const char* key, bool required) {
  const cv::FileNode node = fs[key];
  if (node.empty()) {
    if (required) {
      throw Error(fmt::format("calibration '{}' lacks field '{}' (need M1 D1 M2 D2 R T, as cv::stereoCalibrate writes)",
                              file, key));
    }
    return {};
  }
  // Its declared size is checked before OpenCV allocates it (found by fuzz_calibration: a 12 GB
  // matrix from a 60-byte file). A calibration's matrices are at most 3x4 and 14 coefficients.
  constexpr int kMaxSide = 16;
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!node.isMap() || !rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 || static_cast<int>(rows) > kMaxSide ||
      static_cast<int>(cols) < 1 || static_cast<int>(cols) > kMaxSide || !data.isSeq() ||
      data.size() != static_cast<std::size_t>(static_cast<int>(rows) * static_cast<int>(cols))) {
    throw Error(fmt::format("calibration '{}': field '{}' is not a matrix of at most {}x{} (rows, cols, data)", file,
                            key, kMaxSide, kMaxSide));
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty() || m.channels() != 1) throw Error(fmt::format("calibration '{}': field '{}' is not a matrix", file, key));
  m.convertTo(m, CV_64F);
  if (!cv::checkRange(m)) throw Error(fmt::format("calibration '{}': field '{}' holds NaN or inf", file, key));
  return m;
}

/// A rows x cols matrix; a vector (cols == 1) may be written as a row.
cv::Mat readMat(const cv::FileStorage& fs, const std::string& file, const char* key, int rows, int cols,
                bool required = true) {
  cv::Mat m = readNode(fs, file, key, required);
  if (m.empty()) return m;
  if (cols == 1 && m.total() == static_cast<std::size_t>(rows)) m = m.reshape(1, rows);
  if (m.rows != rows || m.cols != cols) {
    throw Error(fmt::format("calibration '{}': field '{}' is {}x{}, expected {}x{}", file, key, m.rows, m.cols, rows,
                            cols));
  }
  return m;
}

/// Distortion coefficients: 4, 5, 8, 12 or 14 of them (OpenCV's models).
Eigen::VectorXd readDistortion(const cv::FileStorage& fs, const std::string& file, const char* key) {
  const cv::Mat m = readNode(fs, file, key, true);
  const std::size_t n = m.total();
  if ((m.rows != 1 && m.cols != 1) || !(n == 4 || n == 5 || n == 8 || n == 12 || n == 14)) {
    throw Error(fmt::format("calibration '{}': field '{}' must be a vector of 4, 5, 8, 12 or 14 coefficients", file,
                            key));
  }
  Eigen::VectorXd d(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) d[static_cast<Eigen::Index>(i)] = m.at<double>(static_cast<int>(i));
  return d;
}

template <typename Derived>
void toEigen(const cv::Mat& m, Eigen::MatrixBase<Derived>& out) {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> tmp;
  cv::cv2eigen(m, tmp);
  out = tmp;
}

StereoCalibration parseStereoCalibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  const cv::FileStorage fs = detail::openTextStorage(path, "calibration");

  StereoCalibration c;
  toEigen(readMat(fs, file, "M1", 3, 3), c.M1);
  c.D1 = readDistortion(fs, file, "D1");
  toEigen(readMat(fs, file, "M2", 3, 3), c.M2);
  c.D2 = readDistortion(fs, file, "D2");
  toEigen(readMat(fs, file, "R", 3, 3), c.R);
  toEigen(readMat(fs, file, "T", 3, 1), c.T);

  double unit_to_m = 1.0;
  if (const cv::FileNode unit = fs["T_unit"]; !unit.empty()) {
    const std::string u = unit.string();
    if (u == "m") unit_to_m = 1.0;
    else if (u == "cm") unit_to_m = 0.01;
    else if (u == "mm") unit_to_m = 0.001;
    else throw Error(fmt::format("calibration '{}': T_unit = '{}': must be m, cm or mm", file, u));
  }
  c.T *= unit_to_m;
  if (c.T.norm() <= 0.0) throw Error(fmt::format("calibration '{}': T is zero: the baseline must be positive", file));

  const auto side = [&](const cv::FileNode& n, const char* key) {
    const double v = n.isInt() || n.isReal() ? static_cast<double>(n) : -1.0;
    if (!(v >= 1 && v <= 100000)) {
      throw Error(fmt::format("calibration '{}': {} must be a number of pixels in [1, 100000]", file, key));
    }
    return static_cast<int>(v);
  };
  if (const cv::FileNode w = fs["image_width"], h = fs["image_height"]; !w.empty() && !h.empty()) {
    c.width_px = side(w, "image_width");
    c.height_px = side(h, "image_height");
  } else if (const cv::FileNode s = fs["image_size"]; !s.empty() && s.isSeq() && s.size() == 2) {
    c.width_px = side(s[0], "image_size");
    c.height_px = side(s[1], "image_size");
  }

  const cv::Mat r1 = readMat(fs, file, "R1", 3, 3, false);
  if (!r1.empty()) {
    StereoCalibration::Rectification rect;
    toEigen(r1, rect.R1);
    toEigen(readMat(fs, file, "R2", 3, 3), rect.R2);
    toEigen(readMat(fs, file, "P1", 3, 4), rect.P1);
    toEigen(readMat(fs, file, "P2", 3, 4), rect.P2);
    toEigen(readMat(fs, file, "Q", 4, 4), rect.Q);
    rect.P2(0, 3) *= unit_to_m;  // P2 holds Tx * f in T's unit
    rect.Q(3, 2) /= unit_to_m;
    c.rectification = rect;
  }
  return c;
}

}  // namespace

StereoCalibration readStereoCalibration(const std::filesystem::path& path) {
  return detail::guardStorage(path, "calibration", [&] { return parseStereoCalibration(path); });
}

void writeStereoCalibration(const std::filesystem::path& path, const StereoCalibration& c) {
  const bool xml = path.extension() == ".xml";
  cv::FileStorage fs(xml ? ".xml" : ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  const auto put = [&](const char* key, const auto& eigen) {
    cv::Mat m;
    cv::eigen2cv(Eigen::MatrixXd(eigen), m);
    fs << key << m;
  };
  fs << "image_width" << c.width_px << "image_height" << c.height_px;
  put("M1", c.M1);
  put("D1", c.D1.transpose());
  put("M2", c.M2);
  put("D2", c.D2.transpose());
  put("R", c.R);
  put("T", c.T);
  fs << "T_unit" << "m";
  if (c.rectification) {
    put("R1", c.rectification->R1);
    put("R2", c.rectification->R2);
    put("P1", c.rectification->P1);
    put("P2", c.rectification->P2);
    put("Q", c.rectification->Q);
  }
  const std::string text = fs.releaseAndGetString();
  writeFileAtomically(path, text);
}

}  // namespace stereonav::io
