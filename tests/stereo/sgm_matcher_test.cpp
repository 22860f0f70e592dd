// Semi-global matching: both kernels against the plain-loop reference on random pairs, known
// disparities on synthetic pairs, the weak-texture case it exists for, and its input checks.
#include <cmath>

#include <gtest/gtest.h>

#include "matcher_test_support.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/sim/synthetic_stereo.hpp"
#include "stereonav/stereo/sad_matcher.hpp"
#include "stereonav/stereo/sgm_matcher.hpp"
#include "test_support.hpp"

namespace stereonav::stereo {
namespace {

using test::expectErrorMentioning;
using test::expectSameDisparity;
using test::randomImage;
using test::shiftedRandomPair;

struct Case {
  int w, h, min_disp, num_disp, block, paths;
  MatchingCost cost;
  int lr, uniqueness, p2_step;
  int p1 = 0, p2 = 0;  ///< 0: the default
};

TEST(SgmMatcher, BothKernelsEqualThePlainLoopReference) {
  // Ranges below, at and between whole vectors (the AVX-512 kernels' padded lanes), both costs, both
  // path sets, every winner rule, a shifted range and P2 adapted to the intensity step. The census
  // cases with 4 paths and Cmax + P2 <= 127 are the 8-bit kernel's (1 to 3 vectors of 64 lanes, one
  // to six census bytes), the others the 16-bit kernel's.
  const Case cases[] = {
      {70, 19, 0, 64, 5, 4, MatchingCost::kCensus, 1, 0, 8},
      {150, 18, 5, 100, 5, 4, MatchingCost::kCensus, 0, 10, 8},
      {200, 13, 0, 130, 7, 4, MatchingCost::kCensus, 1, 5, 16, 6, 70},
      {45, 21, 1, 30, 3, 4, MatchingCost::kCensus, -1, 0, 0, 3, 40},
      {48, 20, 0, 16, 5, 8, MatchingCost::kCensus, -1, 0, 0},
      {57, 23, 3, 20, 3, 4, MatchingCost::kCensus, 1, 5, 0},
      {90, 21, 0, 40, 7, 8, MatchingCost::kCensus, 0, 10, 16},
      {120, 17, 2, 70, 5, 8, MatchingCost::kBirchfieldTomasi, 1, 5, 8},
      {140, 15, 0, 96, 5, 4, MatchingCost::kBirchfieldTomasi, -1, 15, 0},
      {300, 12, 0, 256, 3, 8, MatchingCost::kCensus, 2, 5, 4},
  };
  std::uint64_t seed = 3;
  for (const Case& c : cases) {
    const auto [left, right] = shiftedRandomPair(c.w, c.h, c.min_disp + c.num_disp / 3, seed++);
    SgmMatcherOptions o;
    o.min_disparity_px = c.min_disp;
    o.num_disparities = c.num_disp;
    o.block_size = c.block;
    o.paths = c.paths;
    o.cost = c.cost;
    o.lr_max_diff_px = c.lr;
    o.uniqueness_ratio_pct = c.uniqueness;
    o.p2_intensity_step = c.p2_step;
    if (c.cost == MatchingCost::kBirchfieldTomasi) o.p1 = 10, o.p2 = 120;
    if (c.p2 > 0) o.p1 = c.p1, o.p2 = c.p2;
    const DisparityImage ref = referenceSgm(left, right, o);
    for (const MatcherKernel kernel : {MatcherKernel::kAuto, MatcherKernel::kPortable}) {
      for (const int threads : {1, 2}) {
        o.kernel = kernel;
        o.threads = threads;
        SgmMatcher matcher(o);
        const std::string what = std::string(kernel == MatcherKernel::kAuto ? "auto" : "portable") + " kernel, " +
                                 std::to_string(threads) + " threads, range " + std::to_string(c.num_disp) + ", " +
                                 std::string(toString(c.cost));
        expectSameDisparity(matcher.compute(left, right), ref, what);
      }
    }
    int valid = 0;
    for (float d : ref.pixels()) valid += !std::isnan(d);
    EXPECT_GT(valid, static_cast<int>(ref.size()) / 3) << "the true shift should be found at most pixels";
  }
}

TEST(SgmMatcher, ReusedForAnotherSizeGivesTheSameAsAFreshMatcher) {
  SgmMatcher reused(SgmMatcherOptions{.num_disparities = 24});
  const auto [l1, r1] = shiftedRandomPair(80, 30, 5, 11);
  const auto [l2, r2] = shiftedRandomPair(64, 40, 9, 12);
  reused.compute(l1, r1);
  expectSameDisparity(reused.compute(l2, r2), SgmMatcher(SgmMatcherOptions{.num_disparities = 24}).compute(l2, r2),
                      "after another size");
  EXPECT_GT(reused.workspaceBytes(), std::size_t{64} * 40 * 24 * 2) << "the first pass's sums are kept";
}

TEST(SgmMatcher, CensusBitsFollowTheWindowRowByRow) {
  ImageU8 image(3, 3, 50);
  image(0, 0) = 10;   // first window pixel darker: the top bit of 8
  image(2, 2) = 200;  // last one brighter: bit 0 clear
  image(1, 0) = 49;   // second darker
  Image<std::uint64_t> census;
  censusTransform(image, 3, census);
  EXPECT_EQ(census(1, 1), 0b11000000u);
  // Replicated borders: the corner pixel's window is its own value and its neighbours'.
  EXPECT_EQ(census(0, 0) & 0xFFu, 0u) << "no neighbour of the darkest pixel is darker";
}

struct Score {
  int evaluated = 0, invalid = 0, wrong = 0;
  double abs_error_sum = 0;
  double shareCorrect() const { return static_cast<double>(evaluated - invalid - wrong) / evaluated; }
  double meanAbsError() const { return abs_error_sum / (evaluated - invalid); }
};

/// Pixels with ground truth, not occluded, a margin from the border and whose match lies a margin inside
/// the right image (the census window of a match at its border sees replicated pixels): invalid, or
/// off by more than `tolerance`.
Score score(const DisparityImage& estimate, const sim::SyntheticStereo& s, int margin, double tolerance) {
  Score st;
  for (int v = margin; v < s.left.height() - margin; ++v)
    for (int u = margin; u < s.left.width() - margin; ++u) {
      if (s.occluded(u, v) != 0 || !std::isfinite(s.disparity(u, v)) || u - s.disparity(u, v) < margin) continue;
      ++st.evaluated;
      if (!std::isfinite(estimate(u, v))) {
        ++st.invalid;
        continue;
      }
      const double e = std::abs(estimate(u, v) - s.disparity(u, v));
      st.wrong += e > tolerance;
      st.abs_error_sum += e;
    }
  return st;
}

TEST(SgmMatcher, IntegerDisparityIsExactAndFractionalIsSubPixel) {
  for (const int d : {0, 7, 23}) {
    const auto s = sim::makeShiftedTexturePair(120, 80, {{0, 1e9, static_cast<double>(d), 0, 0}}, 20 + d, 1.5);
    SgmMatcherOptions o;
    o.num_disparities = 32;
    o.subpixel = false;
    const Score st = score(SgmMatcher(o).compute(s.left, s.right), s, 8, 0.0);
    EXPECT_GT(st.evaluated, 5000);
    EXPECT_EQ(st.wrong, 0) << "d = " << d;
    EXPECT_LT(st.invalid, st.evaluated / 100) << "d = " << d;
  }
  // A slanted plane: d from 4.3 to 15.7 px across the image; sub-pixel estimates.
  const auto slanted = sim::makeShiftedTexturePair(160, 80, {{0, 1e9, 4.3, 11.4 / 160, 0}}, 31, 2.0);
  SgmMatcherOptions o;
  o.num_disparities = 32;
  const Score st = score(SgmMatcher(o).compute(slanted.left, slanted.right), slanted, 8, 0.5);
  EXPECT_LT(st.invalid + st.wrong, st.evaluated / 50);
  EXPECT_LT(st.meanAbsError(), 0.2);
  o.subpixel = false;
  EXPECT_GT(score(SgmMatcher(o).compute(slanted.left, slanted.right), slanted, 8, 0.5).meanAbsError(), st.meanAbsError())
      << "the fit must beat whole pixels";
}

TEST(SgmMatcher, FillsATexturelessBandThatBlockMatchingLeavesInvalid) {
  // Texture left and right, a uniform band of 40 px between, the whole scene at d = 8.
  auto s = sim::makeShiftedTexturePair(160, 60, {{0, 1e9, 8.0, 0, 0}}, 77, 2.0);
  constexpr int kBandBegin = 60, kBandEnd = 100, kDisparity = 8;
  for (int v = 0; v < 60; ++v) {
    for (int u = kBandBegin; u < kBandEnd; ++u) s.left(u, v) = 128;
    for (int u = kBandBegin - kDisparity; u < kBandEnd - kDisparity; ++u) s.right(u, v) = 128;
  }
  const auto bandShare = [&](const DisparityImage& d, bool want_correct) {
    int n = 0, hit = 0;
    for (int v = 5; v < 55; ++v)
      for (int u = kBandBegin + 6; u < kBandEnd - 6; ++u, ++n) {
        const bool ok = std::isfinite(d(u, v)) && std::abs(d(u, v) - kDisparity) <= 1.0f;
        hit += want_correct ? ok : std::isnan(d(u, v));
      }
    return static_cast<double>(hit) / n;
  };
  SadMatcher sad(SadMatcherOptions{.num_disparities = 32});
  EXPECT_GT(bandShare(sad.compute(s.left, s.right), false), 0.95) << "SAD: no texture, no match";
  SgmMatcher sgm(SgmMatcherOptions{.num_disparities = 32});
  EXPECT_GT(bandShare(sgm.compute(s.left, s.right), true), 0.95) << "SGM carries the edges' disparity in";
}

TEST(SgmMatcher, RobustPresetRemovesSpecklesAndKeepsTheSurface) {
  const auto s = sim::makeShiftedTexturePair(160, 80, {{0, 1e9, 12.0, 0, 0}}, 5, 2.0, 6.0);
  SgmMatcherOptions o;
  o.num_disparities = 32;
  o.makeRobust();
  const DisparityImage d = SgmMatcher(o).compute(s.left, s.right);
  EXPECT_GT(score(d, s, 8, 0.5).shareCorrect(), 0.9);
}

TEST(SgmMatcherOptions, BadParametersAreOneLineErrorsNamingTheField) {
  const auto fails = [](SgmMatcherOptions o, const std::string& part, int w = 100) {
    expectErrorMentioning(
        [&] {
          SgmMatcher m(o);
          m.compute(ImageU8(w, 20, 1), ImageU8(w, 20, 1));
        },
        part);
  };
  fails(SgmMatcherOptions{.p1 = 20, .p2 = 10}, "p2 = 10: must be >= p1 = 20");
  fails(SgmMatcherOptions{.block_size = 4}, "block_size = 4: must be odd");
  fails(SgmMatcherOptions{.block_size = 9}, "block_size = 9");
  fails(SgmMatcherOptions{.paths = 5}, "paths = 5: must be 4 or 8");
  fails(SgmMatcherOptions{.num_disparities = 64}, "<= the image width 50", 50);
  fails(SgmMatcherOptions{.num_disparities = 0}, "num_disparities = 0");
  fails(SgmMatcherOptions{.p2 = 9000}, "p2 = 9000");
  try {
    SgmMatcher(SgmMatcherOptions{.p1 = 20, .p2 = 10});
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  SgmMatcher m(SgmMatcherOptions{.num_disparities = 16});
  expectErrorMentioning([&] { m.compute(ImageU8(40, 20), ImageU8(41, 20)); }, "both images must have the same size");
  expectErrorMentioning([&] { m.compute(ImageU8(), ImageU8()); }, "empty");
}

}  // namespace
}  // namespace stereonav::stereo
