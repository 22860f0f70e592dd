#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"

#include <fstream>
#include <limits>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/pfm.hpp"

namespace stereonav::io {
namespace {

cv::Mat readAnyDepth(const std::filesystem::path& path, const char* what) {
  if (!std::filesystem::exists(path)) throw Error(fmt::format("cannot read {} '{}': no such file", what, path.string()));
  cv::Mat m = imreadChecked(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw Error(fmt::format("cannot read {} '{}': not a PNG/PGM image or a PFM file", what, path.string()));
  return m;
}

/// meta.txt: first "key: value" per line, the value ending at two spaces.
std::map<std::string, std::string> readMeta(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("cannot read '{}': a scene folder needs meta.txt", path.string()));
  std::map<std::string, std::string> meta;
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(": ");
    if (colon == std::string::npos || line.starts_with(' ')) continue;
    std::string value = line.substr(colon + 2);
    if (const auto end = value.find("  "); end != std::string::npos) value.resize(end);
    meta.emplace(line.substr(0, colon), value);
  }
  return meta;
}

double metaNumber(const std::map<std::string, std::string>& meta, const std::string& key,
                  const std::filesystem::path& file) {
  const auto it = meta.find(key);
  if (it == meta.end()) throw Error(fmt::format("'{}' lacks '{}'", file.string(), key));
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw Error(fmt::format("'{}': {} = '{}' is not a number", file.string(), key, it->second));
  }
}

}  // namespace

DisparityImage readDisparity(const std::filesystem::path& path, double png_scale, int unknown_value) {
  if (path.extension() == ".pfm") return readPfm(path);
  if (!(png_scale > 0.0)) throw Error(fmt::format("--gt-scale = {}: must be > 0", png_scale));
  cv::Mat m = readAnyDepth(path, "disparity");
  if (m.channels() != 1) {
    throw Error(fmt::format("disparity '{}' has {} channels: ground truth must be a single-channel image or PFM",
                            path.string(), m.channels()));
  }
  if (m.depth() != CV_8U && m.depth() != CV_16U) {
    throw Error(fmt::format("disparity '{}': expected an 8- or 16-bit PNG or a PFM file", path.string()));
  }
  m.convertTo(m, CV_32S);
  DisparityImage out(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v) {
    const int* src = m.ptr<int>(v);
    float* dst = out.row(v);
    for (int u = 0; u < m.cols; ++u) {
      dst[u] = src[u] == unknown_value ? std::numeric_limits<float>::quiet_NaN()
                                       : static_cast<float>(src[u] / png_scale);
    }
  }
  return out;
}

ImageU8 readMask(const std::filesystem::path& path) {
  cv::Mat m = readAnyDepth(path, "mask");
  if (m.depth() != CV_8U) throw Error(fmt::format("mask '{}' must be an 8-bit image", path.string()));
  if (m.channels() > 1) cv::extractChannel(m, m, 0);
  ImageU8 out(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v) std::copy_n(m.ptr<std::uint8_t>(v), m.cols, out.row(v));
  return out;
}

StereoScene readStereoScene(const std::filesystem::path& dir) {
  const auto meta_path = dir / "meta.txt";
  const auto meta = readMeta(meta_path);
  StereoScene scene;
  scene.name = dir.filename().string();
  scene.left = dir / "left.png";
  scene.right = dir / "right.png";
  const auto gt_file = meta.contains("gt_file") ? meta.at("gt_file") : std::string("disp_left.png");
  scene.ground_truth = readDisparity(dir / gt_file, metaNumber(meta, "gt_scale", meta_path),
                                     static_cast<int>(metaNumber(meta, "gt_unknown", meta_path)));
  scene.num_disparities_16 = static_cast<int>(metaNumber(meta, "num_disparities_16", meta_path));
  if (std::filesystem::exists(dir / "mask_nonocc.png")) scene.nonocc_mask = readMask(dir / "mask_nonocc.png");
  return scene;
}

}  // namespace stereonav::io
