// stereonav stereo LEFT RIGHT --out DIR [--calib FILE] [matcher flags]
#include <chrono>
#include <optional>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/io/stereo_products_io.hpp"
#include "stereonav/stereo/stereo_products.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/calibration_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/rectification.hpp"

namespace stereonav::app {

using stereo::runStereo;
using io::writeStereoProducts;
namespace {

struct StereoArgs {
  std::string left, right, out, calib;
  double baseline_m = 0, focal_px = 0;
  stereo::MatcherOptions matcher;
};

void runStereoCommand(const StereoArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  ImageU8 left = io::readGreyImage(a.left), right = io::readGreyImage(a.right);
  ImageRgb8 colour = io::readColourImage(a.left);
  if (!sameSize(left, right)) {
    throw Error(fmt::format("'{}' is {}x{} but '{}' is {}x{}: a stereo pair must have one size", a.left, left.width(),
                            left.height(), a.right, right.width(), right.height()));
  }
  std::vector<StageTime> timings{
      {"read images", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}};

  std::optional<RectifiedGeometry> geometry;
  if (!a.calib.empty()) {
    const auto t1 = std::chrono::steady_clock::now();
    const StereoCalibration calib = io::readStereoCalibration(a.calib);
    const stereo::Rectifier rectifier(calib, left.width(), left.height());
    std::tie(left, right) = rectifier.rectify(left, right);
    colour = rectifier.rectifyLeft(colour);
    geometry = rectifier.geometry();
    timings.push_back({"rectify", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count()});
  } else if (a.baseline_m > 0 || a.focal_px > 0) {
    if (!(a.baseline_m > 0) || !(a.focal_px > 0)) {
      throw Error("--baseline-m and --focal-px go together (a rectified pair's geometry), or use --calib FILE");
    }
    geometry = RectifiedGeometry{left.width(), left.height(), a.focal_px, 0.5 * (left.width() - 1),
                                 0.5 * (left.height() - 1), a.baseline_m, 0.0};
  }
  a.matcher.validateFor(left.width(), left.height());

  StereoProducts products = runStereo(left, right, colour, a.matcher, geometry);
  products.timings.insert(products.timings.begin(), timings.begin(), timings.end());
  const auto t2 = std::chrono::steady_clock::now();
  const auto files = writeStereoProducts(a.out, products, a.matcher.disparityEnd());
  products.timings.push_back(
      {"write outputs", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count()});

  long long valid = 0;
  for (float d : products.disparity.pixels()) valid += std::isfinite(d);
  fmt::print("stereo: {}x{}, {}: {:.1f}% of pixels matched\n", left.width(), left.height(), a.matcher.describe(),
             100.0 * static_cast<double>(valid) / static_cast<double>(products.disparity.size()));
  // 1 %: the Middlebury 2001 scenes, in range at 64, give at most 0.04 %; the aloe pair (its plant
  // nearer than 128 disparities) gives 6.6 % at 64, 1.0 % at 128 and none at 256.
  const double at_end = stereo::rangeEndShare(products.disparity, a.matcher.minDisparity(), a.matcher.numDisparities());
  if (at_end >= 0.01) {
    const int last = a.matcher.minDisparity() + a.matcher.numDisparities() - 1;
    fmt::print(
        "warning: {:.1f}% of the matched pixels lie at the range's end (disparity {}..{}): nearer surfaces are "
        "beyond the range and their disparities are wrong; try --num-disp {}\n",
        100.0 * at_end, last - 1, last, 2 * a.matcher.numDisparities());
  }
  printTimings(products.timings);
  fmt::print("wrote {}/{{{}}}\n", a.out, fmt::join(files, ","));
  if (!geometry) fmt::print("(no --calib: depth.pfm and points.ply need the camera geometry)\n");
}

}  // namespace

void registerStereo(CLI::App& app) {
  auto args = std::make_shared<StereoArgs>();
  CLI::App* cmd = app.add_subcommand("stereo", "disparity, depth and a point cloud from a stereo pair (§III.A)");
  cmd->add_option("LEFT", args->left, "left (reference) image: PNG, PPM/PGM or JPEG")->required();
  cmd->add_option("RIGHT", args->right, "right image")->required();
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--calib", args->calib,
                  "OpenCV stereo calibration (YAML/XML: M1 D1 M2 D2 R T [R1 R2 P1 P2 Q]); the raw pair is rectified");
  cmd->add_option("--baseline-m", args->baseline_m, "baseline of an already rectified pair [m] (with --focal-px)");
  cmd->add_option("--focal-px", args->focal_px, "focal length of an already rectified pair [px]");
  addMatcherFlags(*cmd, args->matcher);
  cmd->callback([args] { runStereoCommand(*args); });
}

}  // namespace stereonav::app
