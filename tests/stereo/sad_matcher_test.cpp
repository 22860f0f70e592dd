// The optimised matcher against the plain-loop reference (STYLE.md: fast path against a slow
// reference), on random inputs, and its input checks.
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/stereo/reference_sad.hpp"
#include "stereonav/stereo/sad_matcher.hpp"
#include "matcher_test_support.hpp"
#include "test_support.hpp"

namespace stereonav::stereo {
namespace {

using test::expectSameDisparity;
using test::randomImage;
using test::shiftedRandomPair;

// Both implementations of the cost volume must equal the reference (kAuto is the AVX-512 kernel on
// machines built for it, and the portable one elsewhere).
constexpr MatcherKernel kKernels[] = {MatcherKernel::kAuto, MatcherKernel::kPortable};
std::string kernelName(MatcherKernel k) { return k == MatcherKernel::kAuto ? "auto kernel" : "portable kernel"; }

SadMatcherOptions plainOptions(int min_disp, int num_disp, int block) {
  return SadMatcherOptions::equation9Only(min_disp, num_disp, block);
}

struct PlainCase {
  int w, h, min_disp, num_disp, block;
};

TEST(SadMatcher, EqualsPlainLoopEquation9OnRandomImages) {
  // Block sizes with unrolled kernels and generic ones (17, 23), u16 and u32 cost paths (23x23x255 > 65535).
  const PlainCase cases[] = {{37, 23, 0, 16, 3}, {41, 19, 2, 13, 5}, {50, 21, 0, 20, 7}, {64, 30, 5, 24, 9},
                             {45, 33, 0, 16, 11}, {40, 26, 1, 9, 13}, {48, 31, 3, 17, 15}, {52, 40, 0, 16, 17},
                             {60, 44, 4, 12, 23}, {300, 20, 0, 270, 5}, {120, 24, 3, 100, 9}};
  std::uint64_t seed = 1;
  for (const PlainCase& c : cases) {
    for (int trial = 0; trial < 2; ++trial, ++seed) {
      const ImageU8 left = randomImage(c.w, c.h, seed), right = randomImage(c.w, c.h, seed + 1000);
      const DisparityImage ref = referenceSad(left, right, c.min_disp, c.num_disp, c.block);
      for (const MatcherKernel kernel : kKernels) {
        SadMatcherOptions o = plainOptions(c.min_disp, c.num_disp, c.block);
        o.kernel = kernel;
        SadMatcher matcher(o);
        expectSameDisparity(matcher.compute(left, right), ref,
                            kernelName(kernel) + " block " + std::to_string(c.block) + " seed " + std::to_string(seed));
      }
    }
  }
}

TEST(SadMatcher, EqualsReferenceWithEveryFilterButSpeckle) {
  std::uint64_t seed = 7;
  for (const auto& [block, num_disp] : {std::pair{5, 20}, std::pair{9, 70}, std::pair{19, 20}, std::pair{7, 40}}) {
    for (const bool sobel : {true, false}) {
      const auto [left, right] = shiftedRandomPair(100, 36, 6 + num_disp / 4, seed++);
      SadMatcherOptions o;  // with texture, uniqueness, left-right check and subpixel
      o.makeRobust();
      o.num_disparities = num_disp;
      o.min_disparity_px = 1;
      o.block_size = block;
      o.prefilter = sobel ? Prefilter::kXSobel : Prefilter::kNone;
      o.texture_threshold = sobel ? 200 : 100;
      o.speckle_window_px = 0;
      const DisparityImage ref = referenceMatch(left, right, o);
      for (const MatcherKernel kernel : kKernels) {
        o.kernel = kernel;
        SadMatcher matcher(o);
        expectSameDisparity(matcher.compute(left, right), ref,
                            kernelName(kernel) + " block " + std::to_string(block) + " range " +
                                std::to_string(num_disp) + (sobel ? " xsobel" : " raw"));
      }
      int valid = 0, invalid = 0;
      for (float d : ref.pixels()) (std::isnan(d) ? invalid : valid)++;
      EXPECT_GT(valid, 100) << "the filters should keep the true matches";
      EXPECT_GT(invalid, 10) << "the filters should reject something on noisy random data";
    }
  }
}

TEST(SadMatcher, TiesGoToTheSmallerDisparityInBothViews) {
  // Two-level images make equal costs common, in the left and in the right view's search.
  ImageU8 left = randomImage(90, 30, 41), right = randomImage(90, 30, 42);
  for (auto* im : {&left, &right})
    for (auto& px : im->pixels()) px = px & 1;
  SadMatcherOptions o = plainOptions(0, 40, 3);
  o.lr_max_diff_px = 0;
  const DisparityImage ref = referenceMatch(left, right, o);
  for (const MatcherKernel kernel : kKernels) {
    o.kernel = kernel;
    SadMatcher matcher(o);
    expectSameDisparity(matcher.compute(left, right), ref, kernelName(kernel));
  }
}

TEST(SadMatcher, ThreadsGiveTheSameResult) {
  const auto [left, right] = shiftedRandomPair(96, 61, 9, 3);
  SadMatcherOptions o;
  o.num_disparities = 32;
  SadMatcher one(o);
  const DisparityImage single = one.compute(left, right);
  for (const int threads : {2, 3, 0}) {
    o.threads = threads;
    SadMatcher many(o);
    expectSameDisparity(many.compute(left, right), single, "threads " + std::to_string(threads));
  }
}

TEST(SadMatcher, ReusedMatcherGivesTheSameResultAcrossSizes) {
  SadMatcherOptions o;
  o.num_disparities = 16;
  SadMatcher matcher(o);
  const auto [l1, r1] = shiftedRandomPair(80, 40, 5, 11);
  const auto [l2, r2] = shiftedRandomPair(50, 30, 3, 12);
  const DisparityImage first = matcher.compute(l1, r1);
  matcher.compute(l2, r2);
  expectSameDisparity(matcher.compute(l1, r1), first, "after a different size");
}

TEST(SadMatcher, SpeckleRemovalOnlyRemoves) {
  const auto [left, right] = shiftedRandomPair(90, 50, 7, 21);
  SadMatcherOptions o;
  o.num_disparities = 24;
  o.speckle_window_px = 0;
  SadMatcher without(o);
  o.speckle_window_px = 60;
  SadMatcher with(o);
  const DisparityImage a = without.compute(left, right), b = with.compute(left, right);
  int removed = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(b.data()[i])) {
      removed += !std::isnan(a.data()[i]);
    } else {
      EXPECT_EQ(a.data()[i], b.data()[i]);
    }
  }
  EXPECT_GT(removed, 0);
}

TEST(SadMatcherOptions, RejectsNonsenseNamingTheField) {
  const auto message = [](SadMatcherOptions o, int w = 100, int h = 100) {
    try {
      o.validateFor(w, h);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SadMatcherOptions o;
  o.block_size = 8;
  EXPECT_NE(message(o).find("block_size = 8"), std::string::npos) << message(o);
  o = {};
  o.block_size = 101;
  EXPECT_NE(message(o, 640, 60).find("no larger than the image"), std::string::npos);
  o = {};
  o.num_disparities = 0;
  EXPECT_NE(message(o).find("num_disparities = 0"), std::string::npos);
  o = {};
  o.num_disparities = 96;
  EXPECT_NE(message(o, 80, 80).find("<= the image width 80"), std::string::npos);
  o = {};
  o.min_disparity_px = -3;
  EXPECT_NE(message(o).find("min_disparity_px = -3"), std::string::npos);
  o = {};
  o.threads = -1;
  EXPECT_NE(message(o).find("threads"), std::string::npos);
  EXPECT_THROW(SadMatcher(SadMatcherOptions{.block_size = 4}), Error);
}

TEST(SadMatcher, RejectsPairsOfDifferentSizes) {
  SadMatcher matcher(SadMatcherOptions{.num_disparities = 16});
  EXPECT_THROW(matcher.compute(randomImage(40, 30, 1), randomImage(41, 30, 2)), Error);
  EXPECT_THROW(matcher.compute(ImageU8(), ImageU8()), Error);
}

TEST(Prefilter, XSobelIsTheCappedGradient) {
  const ImageU8 image = randomImage(20, 10, 5);
  const int cap = 31;
  const ImageU8 out = prefilterXSobel(image, cap);
  const auto px = [&](int u, int v) { return static_cast<int>(image(std::clamp(u, 0, 19), std::clamp(v, 0, 9))); };
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 20; ++u) {
      const int g = (px(u + 1, v - 1) - px(u - 1, v - 1)) + 2 * (px(u + 1, v) - px(u - 1, v)) +
                    (px(u + 1, v + 1) - px(u - 1, v + 1));
      EXPECT_EQ(out(u, v), std::clamp(g, -cap, cap) + cap) << u << "," << v;
    }
}

}  // namespace
}  // namespace stereonav::stereo
