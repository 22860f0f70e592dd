// stereonav stereo-middlebury [--data DIR] [--block N]: stereonav's matcher and cv::StereoBM side by
// side on every scene of a folder of Middlebury-style scenes (../shared/data/stereo/middlebury2001).
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/opencv_peer.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::app {
namespace {

struct MiddleburyArgs {
  std::string data = "../shared/data/stereo/middlebury2001";
  int block = 9;
  int threads = 1;
  bool robust = false;
};

void runMiddlebury(const MiddleburyArgs& a) {
  const std::filesystem::path root(a.data);
  if (!std::filesystem::is_directory(root)) {
    throw Error(fmt::format("--data '{}' is not a directory of scenes (each with left.png right.png meta.txt)", a.data));
  }
  std::vector<std::filesystem::path> scenes;
  for (const auto& entry : std::filesystem::directory_iterator(root))
    if (std::filesystem::exists(entry.path() / "meta.txt")) scenes.push_back(entry.path());
  std::sort(scenes.begin(), scenes.end());
  if (scenes.empty()) throw Error(fmt::format("--data '{}' holds no scene folder with a meta.txt", a.data));

  fmt::print("bad-2px over ground-truth-valid pixels (invalid counts as bad), block {}, min-disp 0\n", a.block);
  fmt::print("{:<10} {:>5} | {:>10} {:>9} {:>8} {:>9} | {:>10} {:>9} {:>8} {:>9}\n", "scene", "disp", "stereonav",
             "density", "nonocc", "interior", "StereoBM", "density", "nonocc", "interior");
  for (const auto& dir : scenes) {
    const io::StereoScene scene = io::readStereoScene(dir);
    const ImageU8 left = io::readGreyImage(scene.left), right = io::readGreyImage(scene.right);
    stereo::SadMatcherOptions o;
    o.num_disparities = scene.num_disparities_16;
    o.block_size = a.block;
    o.threads = a.threads;
    if (a.robust) o.makeRobust();
    stereo::SadMatcher matcher(o);
    const DisparityImage ours = matcher.compute(left, right);
    const DisparityImage bm = stereo::opencvStereoBM(
        left, right, stereo::OpenCvBmSettings{.num_disparities = scene.num_disparities_16, .block_size = a.block});
    const auto mo = stereo::evaluateDisparity(ours, scene.ground_truth);
    const auto mb = stereo::evaluateDisparity(bm, scene.ground_truth);
    const auto nonocc = [&](const DisparityImage& d) {
      return scene.nonocc_mask
                 ? fmt::format("{:.2f}%", 100 * stereo::evaluateDisparity(d, scene.ground_truth, &*scene.nonocc_mask).badAt(2.0))
                 : std::string("-");
    };
    // "interior": columns u >= the disparity range, where StereoBM searches the whole range too.
    ImageU8 interior(left.width(), left.height(), 255);
    for (int v = 0; v < interior.height(); ++v)
      for (int u = 0; u < std::min(scene.num_disparities_16, interior.width()); ++u) interior(u, v) = 0;
    const auto inner = [&](const DisparityImage& d) {
      return 100 * stereo::evaluateDisparity(d, scene.ground_truth, &interior).badAt(2.0);
    };
    fmt::print("{:<10} {:>5} | {:>9.2f}% {:>8.1f}% {:>8} {:>8.2f}% | {:>9.2f}% {:>8.1f}% {:>8} {:>8.2f}%\n", scene.name,
               scene.num_disparities_16, 100 * mo.badAt(2.0), 100 * mo.density, nonocc(ours), inner(ours),
               100 * mb.badAt(2.0), 100 * mb.density, nonocc(bm), inner(bm));
  }
  fmt::print("interior: bad-2px over columns u >= the disparity range (StereoBM leaves the columns left of it empty)\n");
  fmt::print("stereonav {} (x-Sobel 31, texture 10, uniqueness 15, subpixel{});\n"
             "cv::StereoBM at its defaults (x-Sobel 31, texture 10, uniqueness 15, no LR check, no speckle filter)\n",
             a.robust ? "robust preset" : "at its defaults", a.robust ? ", LR 1 px, speckle 100/2 px" : "");
}

}  // namespace

void registerStereoMiddlebury(CLI::App& app) {
  auto args = std::make_shared<MiddleburyArgs>();
  CLI::App* cmd = app.add_subcommand("stereo-middlebury",
                                     "stereonav's matcher vs cv::StereoBM on a folder of Middlebury scenes");
  cmd->add_option("--data", args->data, "folder of scene folders")->capture_default_str();
  cmd->add_option("--block", args->block, "block size for both matchers")->capture_default_str();
  cmd->add_option("--threads", args->threads, "stereonav matcher threads")->capture_default_str();
  cmd->add_flag("--robust", args->robust, "run stereonav's robust preset (LR check + speckle removal)");
  cmd->callback([args] { runMiddlebury(*args); });
}

}  // namespace stereonav::app
