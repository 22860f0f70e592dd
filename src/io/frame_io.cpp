#include "stereonav/io/frame_io.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "opencv_storage.hpp"
#include "stereonav/io/atomic_file.hpp"

namespace stereonav::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double readNumber(const YAML::Node& doc, const std::string& file, const char* key) {
  const YAML::Node node = doc[key];
  if (!node) throw Error(fmt::format("frame file '{}': field '{}' is missing (see docs/formats.md)", file, key));
  return detail::storageNumber(node, fmt::format("frame file '{}': field '{}'", file, key));
}

double readOptional(const YAML::Node& doc, const std::string& file, const char* key) {
  return doc[key] ? readNumber(doc, file, key) : 0.0;
}

/// An image side: a whole number in [1, 100000] (checked before the conversion to int).
int readSide(const YAML::Node& doc, const std::string& file, const char* key) {
  const double v = readNumber(doc, file, key);
  if (!(v >= 1 && v <= 100000) || v != std::floor(v)) {
    throw Error(fmt::format("frame file '{}': field '{}' = {} must be a whole number of pixels in [1, 100000]", file,
                            key, v));
  }
  return static_cast<int>(v);
}

}  // namespace

void writeFrameInfo(const std::filesystem::path& path, const FrameInfo& f) {
  const RectifiedGeometry& g = f.geometry;
  writeFileAtomically(
      path, fmt::format("%YAML:1.0\n---\n# stereonav frame: rectified geometry, head angles, robot pose (docs/formats.md)\n"
                        "image_width: {}\nimage_height: {}\nfocal_px: {:.6f}\ncx_px: {:.6f}\ncy_px: {:.6f}\n"
                        "baseline_m: {:.6f}\ndoffs_px: {:.6f}\npan_deg: {:.6f}\ntilt_deg: {:.6f}\n"
                        "x_m: {:.6f}\ny_m: {:.6f}\nz_m: {:.6f}\nyaw_deg: {:.6f}\npitch_deg: {:.6f}\nroll_deg: {:.6f}\n",
                        g.width_px, g.height_px, g.focal_px, g.cx_px, g.cy_px, g.baseline_m, g.doffs_px,
                        f.pan_rad / kDeg, f.tilt_rad / kDeg, f.pose.x_m, f.pose.y_m, f.pose.z_m, f.pose.yaw_rad / kDeg,
                        f.pose.pitch_rad / kDeg, f.pose.roll_rad / kDeg));
}

FrameInfo readFrameInfo(const std::filesystem::path& path) {
  return detail::guardStorage(path, "frame file", [&] {
    const std::string file = path.string();
    const YAML::Node doc = detail::loadOpenCvStorage(path, "frame file");
    FrameInfo f;
    RectifiedGeometry& g = f.geometry;
    g.width_px = readSide(doc, file, "image_width");
    g.height_px = readSide(doc, file, "image_height");
    g.focal_px = readNumber(doc, file, "focal_px");
    g.cx_px = readNumber(doc, file, "cx_px");
    g.cy_px = readNumber(doc, file, "cy_px");
    g.baseline_m = readNumber(doc, file, "baseline_m");
    g.doffs_px = readOptional(doc, file, "doffs_px");
    if (g.width_px <= 0 || g.height_px <= 0 || g.focal_px <= 0 || g.baseline_m <= 0) {
      throw Error(fmt::format("frame file '{}': image size, focal_px and baseline_m must be positive", file));
    }
    f.pan_rad = readNumber(doc, file, "pan_deg") * kDeg;
    f.tilt_rad = readNumber(doc, file, "tilt_deg") * kDeg;
    f.pose.x_m = readNumber(doc, file, "x_m");
    f.pose.y_m = readNumber(doc, file, "y_m");
    f.pose.z_m = readOptional(doc, file, "z_m");
    f.pose.yaw_rad = readNumber(doc, file, "yaw_deg") * kDeg;
    f.pose.pitch_rad = readOptional(doc, file, "pitch_deg") * kDeg;
    f.pose.roll_rad = readOptional(doc, file, "roll_deg") * kDeg;
    return f;
  });
}

}  // namespace stereonav::io
