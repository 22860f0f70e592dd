// stereonav camera check: a stereo source (--camera) tried before a mission: pairs, sync, rate, and
// the last pair's rectification and disparity as pictures.
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/stereo_products_io.hpp"
#include "stereonav/robot/stereo_source.hpp"
#include "stereonav/stereo/stereo_products.hpp"

namespace stereonav::app {
namespace {

struct CameraCheckArgs {
  std::string camera, out = "stereonav-camera";
  robot::StereoSourceOptions source;
  int frames = 30;
  stereo::MatcherOptions matcher;
};

/// The rectified pair side by side with a horizontal line every 40 rows: in a good rectification a
/// feature lies on the same line in both views.
cv::Mat epipolarCheck(const StereoFrame& f) {
  cv::Mat both;
  cv::hconcat(io::toMat(f.left), io::toMat(f.right), both);
  cv::cvtColor(both, both, cv::COLOR_GRAY2BGR);
  for (int v = 20; v < both.rows; v += 40) cv::line(both, {0, v}, {both.cols - 1, v}, {0, 200, 255}, 1);
  return both;
}

void runCameraCheck(const CameraCheckArgs& a) {
  if (a.frames < 1 || a.frames > 100000) throw Error(fmt::format("--frames {}: give 1 to 100000", a.frames));
  std::unique_ptr<robot::StereoSource> source = robot::openStereoSource(a.camera, a.source);  // before DIR exists
  a.matcher.validateFor(1 << 14, 1 << 14);
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<StereoFrame> last;
  const bool tty = isatty(STDERR_FILENO) != 0;
  for (int i = 0; i < a.frames; ++i) {
    if (std::optional<StereoFrame> f = source->grab(0)) last = std::move(f);
    if (tty) fmt::print(stderr, "\rgrabbing: {} of {}", i + 1, a.frames);
  }
  if (tty) fmt::print(stderr, "\n");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const robot::StereoSourceCounters& c = source->counters();
  fmt::print("camera {}: {} pairs of {} asked for in {:.2f} s ({:.1f} pairs/s); {} failed, {} dropped out of sync\n",
             source->describe(), c.pairs, a.frames, wall_s, static_cast<double>(c.pairs) / std::max(wall_s, 1e-9),
             c.failed, c.dropped);
  if (!last) throw Error(fmt::format("camera {}: no pair came; nothing written", source->describe()));
  const RectifiedGeometry& g = last->geometry;
  fmt::print("rectified {}x{}: focal {:.2f} px, principal point ({:.1f}, {:.1f}) px, baseline {:.4f} m\n", g.width_px,
             g.height_px, g.focal_px, g.cx_px, g.cy_px, g.baseline_m);
  a.matcher.validateFor(last->left.width(), last->left.height());
  cv::Mat colour;
  cv::cvtColor(io::toMat(last->left), colour, cv::COLOR_GRAY2BGR);
  const StereoProducts products = stereo::runStereo(last->left, last->right, io::fromMatBgr(colour), a.matcher, g);
  const std::filesystem::path dir(a.out);
  std::vector<std::string> files =
      io::writeStereoProducts(dir, products, a.matcher.disparityEnd());
  io::writePng(dir / "rectified_check.png", io::fromMatBgr(epipolarCheck(*last)));
  files.push_back("rectified_check.png");
  fmt::print("wrote {}/{{{}}} (the last pair)\n", a.out, fmt::join(files, ","));
}

}  // namespace

void registerCamera(CLI::App& app) {
  CLI::App* camera = app.add_subcommand("camera", "the robot's stereo cameras");
  camera->require_subcommand(1);
  auto a = std::make_shared<CameraCheckArgs>();
  CLI::App* check = camera->add_subcommand(
      "check", "grab pairs from a stereo source: pairs, sync, rate; the last pair rectified, with its disparity");
  check
      ->add_option("--camera", a->camera,
                   "v4l2:/dev/video0,/dev/video1 | sbs:DEVICE_OR_VIDEO | video:L.avi,R.avi | files:DIR | sim:SOCKET")
      ->required();
  check->add_option("--calib", a->source.calib,
                    "a raw source's calibration (stereonav calibrate), or a KITTI calib.txt for rectified images");
  check->add_option("--max-skew", a->source.max_skew_s, "two cameras' frames further apart are not a pair [s]")
      ->capture_default_str();
  check->add_option("--frames", a->frames, "pairs to grab")->capture_default_str();
  check->add_option("--out", a->out, "output directory")->capture_default_str();
  addMatcherFlags(*check, a->matcher);
  check->callback([a] { runCameraCheck(*a); });
}

}  // namespace stereonav::app
