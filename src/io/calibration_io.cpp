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

std::string fieldName(const std::string& file, const char* key) {
  return fmt::format("calibration '{}': field '{}'", file, key);
}

YAML::Node requiredField(const YAML::Node& doc, const std::string& file, const char* key) {
  const YAML::Node node = doc[key];
  if (!node) {
    throw Error(fmt::format("calibration '{}' lacks field '{}' (need M1 D1 M2 D2 R T, as cv::stereoCalibrate writes)",
                            file, key));
  }
  return node;
}

/// A rows x cols matrix; a vector (cols == 1) may be written as a row. Absent and not required: empty.
Eigen::MatrixXd readMat(const YAML::Node& doc, const std::string& file, const char* key, int rows, int cols,
                        bool required = true) {
  if (!required && !doc[key]) return {};
  Eigen::MatrixXd m = detail::storageMatrix(requiredField(doc, file, key), fieldName(file, key));
  if (cols == 1 && m.size() == rows) m = m.reshaped<Eigen::RowMajor>(rows, 1).eval();
  if (m.rows() != rows || m.cols() != cols) {
    throw Error(fmt::format("calibration '{}': field '{}' is {}x{}, expected {}x{}", file, key, m.rows(), m.cols(), rows,
                            cols));
  }
  return m;
}

/// Distortion coefficients: 4, 5, 8, 12 or 14 of them (OpenCV's models).
Eigen::VectorXd readDistortion(const YAML::Node& doc, const std::string& file, const char* key) {
  const Eigen::MatrixXd m = detail::storageMatrix(requiredField(doc, file, key), fieldName(file, key));
  const Eigen::Index n = m.size();
  if ((m.rows() != 1 && m.cols() != 1) || !(n == 4 || n == 5 || n == 8 || n == 12 || n == 14)) {
    throw Error(fmt::format("calibration '{}': field '{}' must be a vector of 4, 5, 8, 12 or 14 coefficients", file,
                            key));
  }
  return m.reshaped();
}

StereoCalibration parseStereoCalibration(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node doc = detail::loadOpenCvStorage(path, "calibration");

  StereoCalibration c;
  c.M1 = readMat(doc, file, "M1", 3, 3);
  c.D1 = readDistortion(doc, file, "D1");
  c.M2 = readMat(doc, file, "M2", 3, 3);
  c.D2 = readDistortion(doc, file, "D2");
  c.R = readMat(doc, file, "R", 3, 3);
  c.T = readMat(doc, file, "T", 3, 1);

  double unit_to_m = 1.0;
  if (const YAML::Node unit = doc["T_unit"]) {
    const std::string u = unit.IsScalar() ? unit.Scalar() : std::string("(not a word)");
    if (u == "m") unit_to_m = 1.0;
    else if (u == "cm") unit_to_m = 0.01;
    else if (u == "mm") unit_to_m = 0.001;
    else throw Error(fmt::format("calibration '{}': T_unit = '{}': must be m, cm or mm", file, u));
  }
  c.T *= unit_to_m;
  if (c.T.norm() <= 0.0) throw Error(fmt::format("calibration '{}': T is zero: the baseline must be positive", file));

  const auto side = [&](const YAML::Node& n, const char* key) {
    double v = -1.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) v = -1.0;
    if (!(v >= 1 && v <= 100000)) {
      throw Error(fmt::format("calibration '{}': {} must be a number of pixels in [1, 100000]", file, key));
    }
    return static_cast<int>(v);
  };
  if (const YAML::Node w = doc["image_width"], h = doc["image_height"]; w && h) {
    c.width_px = side(w, "image_width");
    c.height_px = side(h, "image_height");
  } else if (const YAML::Node s = doc["image_size"]; s && s.IsSequence() && s.size() == 2) {
    c.width_px = side(s[0], "image_size");
    c.height_px = side(s[1], "image_size");
  }

  const Eigen::MatrixXd r1 = readMat(doc, file, "R1", 3, 3, false);
  if (r1.size() > 0) {
    StereoCalibration::Rectification rect;
    rect.R1 = r1;
    rect.R2 = readMat(doc, file, "R2", 3, 3);
    rect.P1 = readMat(doc, file, "P1", 3, 4);
    rect.P2 = readMat(doc, file, "P2", 3, 4);
    rect.Q = readMat(doc, file, "Q", 4, 4);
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
