// stereonav demo: the stereo stage alone, with no file from outside the repository. The simulator
// renders a built-in world from its start pose with a Bumblebee-like rig (640x480, 12 cm baseline);
// the pair is matched and reprojected, and every product measured against the renderer's truth.
#include <opencv2/imgproc.hpp>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/io/stereo_products_io.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/stereo/stereo_products.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/pfm.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/opencv_peer.hpp"

namespace stereonav::app {

using mission::renderView;
using stereo::runStereo;
using mission::viewFrom;
using io::writeStereoProducts;
namespace {

struct DemoArgs {
  std::string out = "stereonav-demo", world = "room";
  double tilt_deg = 15;
  std::uint64_t seed = 1;
  stereo::MatcherOptions matcher = perception::robotMatcher();  // what a robot runs: robust, 128 disparities
};

/// Depth error of the valid pixels against the true depth: median |z - z_true| / z_true.
double medianRelativeDepthError(const DepthImage& depth, const DepthImage& truth, const ImageU8& visible) {
  std::vector<double> errors;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const float z = depth.data()[i], t = truth.data()[i];
    if (std::isfinite(z) && std::isfinite(t) && visible.data()[i] != 0) errors.push_back(std::abs(z - t) / t);
  }
  if (errors.empty()) return std::nan("");
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
  return errors[errors.size() / 2];
}

void runDemo(const DemoArgs& a) {
  if (std::abs(a.tilt_deg) > 80) throw Error(fmt::format("--tilt {}: the head tilts at most +-80 degrees", a.tilt_deg));
  const sim::World world = sim::loadWorld(a.world);
  const sim::StereoCameraModel camera;
  a.matcher.validateFor(camera.width_px, camera.height_px);
  fmt::print("rendering world '{}' from its start, head tilted {} deg down ({}x{}, {} m baseline, noise seed {}) ...\n",
             world.name, a.tilt_deg, camera.width_px, camera.height_px, camera.baseline_m, a.seed);
  const sim::StereoRenderer renderer(world, camera, sim::RenderOptions{.colour = true});
  sim::RenderedStereo scene;
  renderView(renderer, viewFrom(world, world.start, 0.0, degToRad(a.tilt_deg)), a.seed, scene);
  StereoProducts products =
      runStereo(scene.left, scene.right, scene.left_colour, a.matcher, scene.geometry, /*warm_up=*/true);

  const ImageU8 visible = stereo::visibleInRight(scene.disparity);  // truth known and seen by both cameras
  const auto ours = stereo::evaluateDisparity(products.disparity, scene.disparity, &visible);
  // The OpenCV peer of the chosen matcher: StereoBM with the same settings, or StereoSGBM (5 paths,
  // block 5, OpenCV's suggested P1 and P2).
  const bool sad = a.matcher.kind == stereo::MatcherKind::kSad;
  const stereo::SadMatcherOptions& m = a.matcher.sad;
  std::optional<stereo::DisparityMetrics> peer;
  if (a.matcher.numDisparities() % 16 == 0 && a.matcher.minDisparity() == 0 && (!sad || m.block_size >= 5)) {
    peer = stereo::evaluateDisparity(
        sad ? stereo::opencvStereoBM(scene.left, scene.right,
                                     {.num_disparities = m.num_disparities,
                                      .block_size = m.block_size,
                                      .speckle_window_px = m.speckle_window_px,
                                      .speckle_range_px = m.speckle_range_px,
                                      .lr_max_diff_px = m.lr_max_diff_px})
            : stereo::opencvStereoSGBM(scene.left, scene.right, {.num_disparities = a.matcher.numDisparities()}),
        scene.disparity, &visible);
  }

  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  io::writePng(dir / "left.png", scene.left);
  io::writePng(dir / "right.png", scene.right);
  io::writePfm(dir / "disparity_gt.pfm", scene.disparity);
  auto files = writeStereoProducts(dir, products, a.matcher.disparityEnd());
  // One picture for a person: left image | computed disparity | true disparity.
  const io::ColourScale scale{0.0f, static_cast<float>(a.matcher.disparityEnd()),
                              "disparity px"};
  cv::Mat left_bgr, panel;
  cv::cvtColor(io::toMat(scene.left), left_bgr, cv::COLOR_GRAY2BGR);
  cv::Mat computed = io::colourise(products.disparity, scale), truth = io::colourise(scene.disparity, scale);
  cv::copyMakeBorder(left_bgr, left_bgr, 0, 0, 0, computed.cols - left_bgr.cols, cv::BORDER_CONSTANT,
                     cv::Scalar(40, 40, 40));
  cv::hconcat(std::vector<cv::Mat>{left_bgr, computed, truth}, panel);
  const auto caption = [&](const std::string& text, int x) {
    cv::putText(panel, text, cv::Point(x + 8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 2,
                cv::LINE_AA);
  };
  caption("left image", 0);
  caption(sad ? "stereonav SAD disparity" : "stereonav SGM disparity", computed.cols);
  caption("ground truth", 2 * computed.cols);
  io::writePng(dir / "overview.png", panel);
  files.insert(files.begin(), {"overview.png", "left.png", "right.png", "disparity_gt.pfm"});

  fmt::print("\nstages (a second frame, buffers warm; {} matcher thread{}):\n", a.matcher.threads(),
             a.matcher.threads() == 1 ? "" : "s");
  printTimings(products.timings);
  fmt::print("\naccuracy against the renderer's ground truth ({} pixels seen by both cameras):\n",
             ours.evaluated_pixels);
  fmt::print("  {:<12} {:>8} {:>8} {:>8} {:>8}\n", "", "bad>1px", "bad>2px", "density", "MAE px");
  fmt::print("  {:<12} {:>7.2f}% {:>7.2f}% {:>7.1f}% {:>8.3f}\n", "stereonav", 100 * ours.badAt(1.0),
             100 * ours.badAt(2.0), 100 * ours.density, ours.mean_abs_error_px);
  if (peer) {
    fmt::print("  {:<12} {:>7.2f}% {:>7.2f}% {:>7.1f}% {:>8.3f}\n", sad ? "cv::StereoBM" : "cv::StereoSGBM",
               100 * peer->badAt(1.0), 100 * peer->badAt(2.0), 100 * peer->density, peer->mean_abs_error_px);
  }
  fmt::print("  (stereonav: {};\n   {})\n", a.matcher.describe(),
             sad ? "cv::StereoBM with the same block, range, LR check and speckle filter"
                 : "cv::StereoSGBM: MODE_SGBM, block 5, P1 8*5^2, P2 32*5^2, its LR check at 1 px");
  fmt::print("  median depth error of matched pixels: {:.2f}% of the distance\n",
             100 * medianRelativeDepthError(*products.depth, scene.depth, visible));
  fmt::print("\nwrote {}/{{{}}}\n", a.out, fmt::join(files, ","));
}

}  // namespace

void registerDemo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("demo", "render a stereo pair of a world, match it and check it (no files needed)");
  cmd->add_option("--out", args->out, "output directory")->capture_default_str();
  cmd->add_option("--world", args->world, "built-in world or world file, seen from its start pose")->capture_default_str();
  cmd->add_option("--tilt", args->tilt_deg, "head tilt down [deg]")->capture_default_str();
  cmd->add_option("--seed", args->seed, "sensor noise seed")->capture_default_str();
  addMatcherFlags(*cmd, args->matcher);
  cmd->callback([args] { runDemo(*args); });
}

}  // namespace stereonav::app
