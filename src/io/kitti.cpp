#include "stereonav/io/kitti.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/image_io.hpp"

namespace stereonav::io {

RectifiedGeometry readKittiCalibration(const std::filesystem::path& path, int width_px, int height_px) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot read the KITTI calibration", path.string()));
  // Rows `P0: ...`, `P1: ...` (KITTI's files), or bare rows of 12 numbers: the first P0, the second P1.
  std::map<std::string, std::array<double, 12>> rows;
  int bare = 0;
  std::string line;
  for (int number = 1; std::getline(in, line) && number <= 100; ++number) {
    std::string key;
    std::string values_text = line;
    if (const std::size_t colon = line.find(':'); colon != std::string::npos) {
      key = line.substr(0, colon);
      values_text = line.substr(colon + 1);
      if (key != "P0" && key != "P1") continue;
    } else {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      key = bare == 0 ? "P0" : bare == 1 ? "P1" : "";
      ++bare;
      if (key.empty()) continue;
    }
    std::istringstream values(values_text);
    std::array<double, 12> p{};
    for (double& v : p) {
      if (!(values >> v) || !std::isfinite(v)) {
        throw Error(
            fmt::format("{}:{}: row {} needs 12 numbers (a 3x4 projection matrix)", path.string(), number, key));
      }
    }
    rows[key] = p;
  }
  for (const char* key : {"P0", "P1"}) {
    if (!rows.count(key)) {
      throw Error(fmt::format("{}: no row {} (KITTI's calib.txt: P0 then P1, 12 numbers each)", path.string(), key));
    }
  }
  const auto& p0 = rows["P0"];
  const auto& p1 = rows["P1"];
  RectifiedGeometry g;
  g.width_px = width_px;
  g.height_px = height_px;
  g.focal_px = p0[0];
  g.cx_px = p0[2];
  g.cy_px = p0[6];
  g.baseline_m = p1[0] > 0 ? -p1[3] / p1[0] : 0.0;
  g.doffs_px = p1[2] - p0[2];
  if (!(g.focal_px > 0) || !(g.baseline_m > 0)) {
    throw Error(fmt::format("{}: P0/P1 give focal {} px and baseline {} m; both must be > 0", path.string(), g.focal_px,
                            g.baseline_m));
  }
  return g;
}

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxFrames = 1000000;  // a bound before anything is allocated per frame

std::vector<Eigen::Isometry3d> parsePoses(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot read the KITTI poses", path.string()));
  std::vector<Eigen::Isometry3d> poses;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (poses.size() >= kMaxFrames) throw Error(fmt::format("{}: more than {} poses", path.string(), kMaxFrames));
    std::istringstream values(line);
    Eigen::Matrix<double, 3, 4, Eigen::RowMajor> m;
    for (int k = 0; k < 12; ++k) {
      if (!(values >> m.data()[k]) || !std::isfinite(m.data()[k])) {
        throw Error(fmt::format("{}:{}: a pose needs 12 numbers (a 3x4 row-major [R|t])", path.string(), number));
      }
    }
    std::string extra;
    if (values >> extra) throw Error(fmt::format("{}:{}: more than 12 numbers in a pose", path.string(), number));
    const Eigen::Matrix3d r = m.leftCols<3>();
    if (!((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-3) || !(r.determinant() > 0)) {
      throw Error(fmt::format("{}:{}: the pose's 3x3 part is not a rotation", path.string(), number));
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = r;
    t.translation() = m.col(3);
    poses.push_back(t);
  }
  return poses;
}

std::vector<fs::path> imagesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".png" && ext != ".pgm" && ext != ".ppm" && ext != ".jpg")) continue;
    if (files.size() >= kMaxFrames) throw Error(fmt::format("{}: more than {} images", dir.string(), kMaxFrames));
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

fs::path firstExisting(const fs::path& dir, const char* a, const char* b) {
  return fs::is_directory(dir / a) ? dir / a : fs::is_directory(dir / b) ? dir / b : fs::path();
}

}  // namespace

std::vector<Eigen::Isometry3d> readKittiPoses(const fs::path& path) { return parsePoses(path); }

KittiSequence openKittiSequence(const fs::path& dir, bool require_poses) {
  if (!fs::is_directory(dir)) throw Error(fmt::format("{}: no such sequence directory", dir.string()));
  const fs::path left_dir = firstExisting(dir, "left", "image_0"), right_dir = firstExisting(dir, "right", "image_1");
  if (left_dir.empty() || right_dir.empty()) {
    throw Error(fmt::format("{}: a sequence needs left/ and right/ (or image_0/ and image_1/) image folders", dir.string()));
  }
  KittiSequence s;
  s.dir = dir;
  s.left = imagesIn(left_dir);
  if (s.left.empty()) throw Error(fmt::format("{}: no images", left_dir.string()));
  for (const fs::path& l : s.left) {
    const fs::path r = right_dir / l.filename();
    if (!fs::exists(r)) throw Error(fmt::format("{}: missing; every left image needs its right of the same name", r.string()));
    s.right.push_back(r);
  }
  const std::size_t rights = imagesIn(right_dir).size();
  if (rights != s.left.size()) {
    throw Error(fmt::format("{}: {} images, but {} has {}: the pairs must match", right_dir.string(), rights,
                            left_dir.string(), s.left.size()));
  }
  const cv::Mat first = imreadChecked(s.left.front(), cv::IMREAD_GRAYSCALE);
  if (first.empty()) throw Error(fmt::format("{}: not a readable image", s.left.front().string()));
  s.geometry = readKittiCalibration(dir / "calib.txt", first.cols, first.rows);
  const fs::path poses = dir / "poses.txt";
  if (fs::exists(poses)) {
    s.poses = parsePoses(poses);
    if (s.poses.size() != s.left.size()) {
      throw Error(fmt::format("{}: {} poses for {} image pairs: one pose a pair", poses.string(), s.poses.size(),
                              s.left.size()));
    }
  } else if (require_poses) {
    throw Error(fmt::format("{}: missing; the ground truth (one 3x4 [R|t] row a frame) is needed", poses.string()));
  }
  const fs::path times = dir / "times.txt";
  if (fs::exists(times)) {
    std::ifstream in(times);
    double t;
    while (s.times_s.size() <= s.left.size() && in >> t) {
      if (!std::isfinite(t) || (!s.times_s.empty() && !(t > s.times_s.back()))) {
        throw Error(fmt::format("{}: times must be finite and increasing (row {})", times.string(), s.times_s.size() + 1));
      }
      s.times_s.push_back(t);
    }
    if (s.times_s.size() != s.left.size() || !in.eof()) {
      throw Error(fmt::format("{}: one time a pair ({} pairs)", times.string(), s.left.size()));
    }
  } else {
    for (std::size_t i = 0; i < s.left.size(); ++i) s.times_s.push_back(0.1 * static_cast<double>(i));
  }
  return s;
}

}  // namespace stereonav::io
