// The accuracy bar on real data: on every Middlebury 2001 scene, at default settings, stereonav's
// bad-2px over ground-truth-valid pixels (invalid = bad) is no worse than cv::StereoBM's with the
// same block size and disparity range; and semi-global matching's no worse than cv::StereoSGBM's
// (MODE_SGBM, block 5, P1 = 8*5^2, P2 = 32*5^2), with a lower mean. Skips visibly without ../shared/data.
#include <filesystem>

#include <gtest/gtest.h>

#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/opencv_peer.hpp"
#include "stereonav/stereo/sad_matcher.hpp"
#include "stereonav/stereo/sgm_matcher.hpp"
#include "test_support.hpp"

namespace stereonav::stereo {
namespace {

TEST(Middlebury2001, NoWorseThanStereoBMOnEveryScene) {
  STEREONAV_REQUIRE_SHARED_DATA("stereo/middlebury2001");
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir)) {
    if (!std::filesystem::exists(entry.path() / "meta.txt")) continue;
    ++scenes;
    const io::StereoScene scene = io::readStereoScene(entry.path());
    const ImageU8 left = io::readGreyImage(scene.left), right = io::readGreyImage(scene.right);
    SadMatcher matcher(SadMatcherOptions{.num_disparities = scene.num_disparities_16, .block_size = 9});
    const auto ours = evaluateDisparity(matcher.compute(left, right), scene.ground_truth);
    const auto bm = evaluateDisparity(
        opencvStereoBM(left, right, {.num_disparities = scene.num_disparities_16, .block_size = 9}), scene.ground_truth);
    EXPECT_LE(ours.badAt(2.0), bm.badAt(2.0)) << scene.name;
    EXPECT_GE(ours.density, 0.8) << scene.name;
    // Beyond the bar: where the robust preset keeps a pixel, it is right more often.
    SadMatcher robust(SadMatcherOptions{.num_disparities = scene.num_disparities_16, .block_size = 9}.makeRobust());
    const auto r = evaluateDisparity(robust.compute(left, right), scene.ground_truth);
    EXPECT_LT(r.mean_abs_error_px, ours.mean_abs_error_px) << scene.name;
  }
  EXPECT_EQ(scenes, 8);
}

TEST(Middlebury2001, SgmNoWorseThanStereoSGBMOnEverySceneAndBetterOnAverage) {
  STEREONAV_REQUIRE_SHARED_DATA("stereo/middlebury2001");
  int scenes = 0;
  double ours_sum = 0, sgbm_sum = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir)) {
    if (!std::filesystem::exists(entry.path() / "meta.txt")) continue;
    ++scenes;
    const io::StereoScene scene = io::readStereoScene(entry.path());
    const ImageU8 left = io::readGreyImage(scene.left), right = io::readGreyImage(scene.right);
    SgmMatcher matcher(SgmMatcherOptions{.num_disparities = scene.num_disparities_16});
    const double ours = evaluateDisparity(matcher.compute(left, right), scene.ground_truth).badAt(2.0);
    const double sgbm =
        evaluateDisparity(opencvStereoSGBM(left, right, {.num_disparities = scene.num_disparities_16}), scene.ground_truth)
            .badAt(2.0);
    EXPECT_LE(ours, sgbm) << scene.name;
    ours_sum += ours, sgbm_sum += sgbm;
  }
  EXPECT_EQ(scenes, 8);
  EXPECT_LT(ours_sum, sgbm_sum);
}

}  // namespace
}  // namespace stereonav::stereo
