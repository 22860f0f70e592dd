// stereonav stereo-middlebury [--data DIR] [--matcher sad|sgm] [matcher flags]: stereonav's matcher,
// cv::StereoBM and cv::StereoSGBM side by side on every scene of a folder of Middlebury-style scenes
// (../shared/data/stereo/middlebury2001), and their means.
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/opencv_peer.hpp"
#include "cli_flags.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::app {
namespace {

struct MiddleburyArgs {
  std::string data = "../shared/data/stereo/middlebury2001";
  stereo::MatcherOptions matcher;
};

struct Row {
  double bad2 = 0, density = 0, interior = 0;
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
  a.matcher.validate();

  const bool sad = a.matcher.kind == stereo::MatcherKind::kSad;
  const int bm_block = sad ? a.matcher.sad.block_size : 9;
  fmt::print("bad-2px over all ground-truth pixels (invalid counts as bad) | density | bad-2px of the interior\n");
  fmt::print("{:<10} {:>4} | {:>25} | {:>25} | {:>25}\n", "scene", "disp", sad ? "stereonav SAD" : "stereonav SGM",
             fmt::format("cv::StereoBM {}", bm_block), "cv::StereoSGBM");
  const auto cell = [](const Row& r) { return fmt::format("{:>7.2f}% {:>6.1f}% {:>8.2f}%", 100 * r.bad2, 100 * r.density, 100 * r.interior); };
  Row sum[3];
  int nonocc_scenes = 0;
  std::string nonocc_line;
  for (const auto& dir : scenes) {
    const io::StereoScene scene = io::readStereoScene(dir);
    const ImageU8 left = io::readGreyImage(scene.left), right = io::readGreyImage(scene.right);
    stereo::MatcherOptions o = a.matcher;
    o.setRange(0, scene.num_disparities_16);
    const DisparityImage results[3] = {
        stereo::StereoMatcher(o).compute(left, right),
        stereo::opencvStereoBM(left, right, {.num_disparities = scene.num_disparities_16, .block_size = bm_block}),
        stereo::opencvStereoSGBM(left, right, {.num_disparities = scene.num_disparities_16}),
    };
    // "interior": columns u >= the disparity range, where StereoBM searches the whole range too.
    ImageU8 interior(left.width(), left.height(), 255);
    for (int v = 0; v < interior.height(); ++v)
      for (int u = 0; u < std::min(scene.num_disparities_16, interior.width()); ++u) interior(u, v) = 0;
    Row rows[3];
    for (int i = 0; i < 3; ++i) {
      const auto all = stereo::evaluateDisparity(results[i], scene.ground_truth);
      rows[i] = {all.badAt(2.0), all.density,
                 stereo::evaluateDisparity(results[i], scene.ground_truth, &interior).badAt(2.0)};
      sum[i].bad2 += rows[i].bad2, sum[i].density += rows[i].density, sum[i].interior += rows[i].interior;
    }
    if (scene.nonocc_mask) {
      ++nonocc_scenes;
      nonocc_line += fmt::format("  {}: non-occluded bad-2px {:.2f}% / {:.2f}% / {:.2f}%\n", scene.name,
                                 100 * stereo::evaluateDisparity(results[0], scene.ground_truth, &*scene.nonocc_mask).badAt(2.0),
                                 100 * stereo::evaluateDisparity(results[1], scene.ground_truth, &*scene.nonocc_mask).badAt(2.0),
                                 100 * stereo::evaluateDisparity(results[2], scene.ground_truth, &*scene.nonocc_mask).badAt(2.0));
    }
    fmt::print("{:<10} {:>4} | {} | {} | {}\n", scene.name, scene.num_disparities_16, cell(rows[0]), cell(rows[1]),
               cell(rows[2]));
  }
  const double n = static_cast<double>(scenes.size());
  for (Row& r : sum) r.bad2 /= n, r.density /= n, r.interior /= n;
  fmt::print("{:<10} {:>4} | {} | {} | {}\n", "mean", "", cell(sum[0]), cell(sum[1]), cell(sum[2]));
  if (nonocc_scenes > 0) fmt::print("{}", nonocc_line);
  fmt::print("interior: columns u >= the disparity range (StereoBM leaves the columns left of it empty)\n");
  fmt::print("stereonav: {} (the range: each scene's num_disparities_16)\n", a.matcher.describe());
  fmt::print("cv::StereoBM at its defaults (x-Sobel 31, texture 10, uniqueness 15, no LR check, no speckle filter)\n");
  fmt::print("cv::StereoSGBM: MODE_SGBM, block 5, P1 = 8*5^2, P2 = 32*5^2, the rest at its defaults (LR check 1 px)\n");
}

}  // namespace

void registerStereoMiddlebury(CLI::App& app) {
  auto args = std::make_shared<MiddleburyArgs>();
  CLI::App* cmd = app.add_subcommand("stereo-middlebury",
                                     "stereonav's matcher vs cv::StereoBM and cv::StereoSGBM on a folder of Middlebury scenes");
  cmd->add_option("--data", args->data, "folder of scene folders")->capture_default_str();
  addMatcherFlags(*cmd, args->matcher);
  cmd->callback([args] { runMiddlebury(*args); });
}

}  // namespace stereonav::app
