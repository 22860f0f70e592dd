// Analytic worlds with known disparity (STYLE.md): a random-texture pair shifted by a known field.
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/sim/synthetic_stereo.hpp"
#include "stereonav/stereo/evaluation.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::stereo {
namespace {

using sim::DisparityStrip;
using sim::makeShiftedTexturePair;

/// Pixels with ground truth, not occluded, and at least a window away from the image border.
ImageU8 evaluationMask(const sim::SyntheticStereo& s, int margin) {
  ImageU8 mask(s.left.width(), s.left.height(), 0);
  for (int v = margin; v < mask.height() - margin; ++v)
    for (int u = margin; u < mask.width() - margin; ++u)
      mask(u, v) = (s.occluded(u, v) == 0 && std::isfinite(s.disparity(u, v))) ? 255 : 0;
  return mask;
}

struct Stats {
  int evaluated = 0, invalid = 0, wrong = 0;
  double max_error = 0;
};

Stats compare(const DisparityImage& estimate, const sim::SyntheticStereo& s, const ImageU8& mask, double tolerance) {
  Stats st;
  for (int v = 0; v < mask.height(); ++v)
    for (int u = 0; u < mask.width(); ++u) {
      if (!mask(u, v)) continue;
      ++st.evaluated;
      const float e = estimate(u, v);
      if (std::isnan(e)) {
        ++st.invalid;
        continue;
      }
      const double err = std::abs(e - s.disparity(u, v));
      st.max_error = std::max(st.max_error, err);
      st.wrong += err > tolerance;
    }
  return st;
}

TEST(SyntheticAccuracy, FrontoParallelIntegerDisparityIsExact) {
  for (const int d : {0, 7, 23}) {
    const auto s = makeShiftedTexturePair(120, 80, {{0, 1e9, static_cast<double>(d), 0, 0}}, 10 + d, 1.5);
    SadMatcherOptions o;
    o.num_disparities = 32;
    o.subpixel = false;
    SadMatcher matcher(o);
    const Stats st = compare(matcher.compute(s.left, s.right), s, evaluationMask(s, 8), 0.0);
    EXPECT_GT(st.evaluated, 5000);
    EXPECT_EQ(st.wrong, 0) << "d = " << d << ", max error " << st.max_error;
    EXPECT_LT(st.invalid, st.evaluated / 100) << "d = " << d;
  }
}

TEST(SyntheticAccuracy, FractionalDisparitySubpixelWithinQuarterPixel) {
  for (const double d : {5.25, 9.5, 14.8, 21.6}) {
    const auto s = makeShiftedTexturePair(200, 100, {{0, 1e9, d, 0, 0}}, 31, 3.0);
    const ImageU8 mask = evaluationMask(s, 30);  // away from the left border's partial range
    // Without a prefilter, on every pixel.
    SadMatcherOptions o;
    o.num_disparities = 32;
    o.prefilter = Prefilter::kNone;
    SadMatcher raw(o);
    const DisparityImage estimate = raw.compute(s.left, s.right);
    const Stats st = compare(estimate, s, mask, 0.25);
    EXPECT_GT(st.evaluated, 5000);
    EXPECT_EQ(st.wrong, 0) << "d = " << d << ", max error " << st.max_error;
    EXPECT_LT(st.invalid, st.evaluated / 100) << "d = " << d;
    EXPECT_LT(evaluateDisparity(estimate, s.disparity, &mask).mean_abs_error_px, 0.05) << "d = " << d;
    // The default x-Sobel prefilter clamps this high-contrast texture's gradients at 31 (as
    // cv::StereoBM does), which costs subpixel precision: 99% within 0.25 px, 99.9% within 0.5 px.
    SadMatcher filtered(SadMatcherOptions{.num_disparities = 32});
    const DisparityImage clamped = filtered.compute(s.left, s.right);
    const Stats quarter = compare(clamped, s, mask, 0.25), half = compare(clamped, s, mask, 0.5);
    EXPECT_LT(quarter.wrong, quarter.evaluated / 100) << "d = " << d << ", max error " << quarter.max_error;
    EXPECT_LT(half.wrong, half.evaluated / 1000) << "d = " << d << ", max error " << half.max_error;
    EXPECT_LT(evaluateDisparity(clamped, s.disparity, &mask).mean_abs_error_px, 0.1) << "d = " << d;
  }
}

TEST(SyntheticAccuracy, SlantedPlaneSubpixel) {
  // d from 6 to 30 px across the image and 2 px down it: every subpixel phase occurs. A square window
  // assumes a fronto-parallel surface, so a few pixels miss the quarter pixel; nearly all must not.
  const auto s = makeShiftedTexturePair(200, 120, {{0, 1e9, 6.0, 24.0 / 200.0, 2.0 / 120.0}}, 5, 3.0);
  SadMatcherOptions o;
  o.num_disparities = 40;
  SadMatcher matcher(o);
  const DisparityImage estimate = matcher.compute(s.left, s.right);
  const ImageU8 mask = evaluationMask(s, 12);
  const Stats quarter = compare(estimate, s, mask, 0.25), gross = compare(estimate, s, mask, 1.0);
  EXPECT_GT(quarter.evaluated, 15000);
  EXPECT_LT(quarter.wrong, quarter.evaluated * 3 / 100) << "more than 3% beyond 0.25 px";
  EXPECT_LT(gross.wrong, gross.evaluated / 200) << "more than 0.5% beyond 1 px";
  EXPECT_LT(quarter.invalid, quarter.evaluated / 50);
  // Subpixel refinement must beat integer disparities clearly.
  o.subpixel = false;
  SadMatcher integer(o);
  const auto refined = evaluateDisparity(estimate, s.disparity, &mask);
  const auto rounded = evaluateDisparity(integer.compute(s.left, s.right), s.disparity, &mask);
  EXPECT_LT(refined.mean_abs_error_px, 0.6 * rounded.mean_abs_error_px);
}

TEST(SyntheticAccuracy, StepWithOccludedStripIsExactOutsideTheStrip) {
  // Background at 8 px, a nearer strip at 20 px over columns [60, 110): the 12 px left of the strip
  // are occluded in the right view.
  const auto s = makeShiftedTexturePair(
      160, 80, {{0, 60, 8.0, 0, 0}, {60, 110, 20.0, 0, 0}, {110, 1e9, 8.0, 0, 0}}, 77, 2.0);
  int occluded = 0;
  for (int u = 48; u < 60; ++u) occluded += s.occluded(u, 40) != 0;
  EXPECT_EQ(occluded, 12) << "the generator's occlusion mask";
  SadMatcherOptions o;
  o.num_disparities = 32;
  o.subpixel = false;
  o.makeRobust();
  SadMatcher matcher(o);
  const DisparityImage estimate = matcher.compute(s.left, s.right);
  // Away from the depth edges by half a window (the window straddles them there).
  ImageU8 mask = evaluationMask(s, 8);
  for (int v = 0; v < mask.height(); ++v)
    for (int u : {60, 110})
      for (int du = -4; du <= 4; ++du) mask(u + du, v) = 0;
  const Stats st = compare(estimate, s, mask, 0.0);
  EXPECT_EQ(st.wrong, 0) << "max error " << st.max_error;
  // The left-right check rejects the occluded strip instead of guessing.
  int strip = 0, rejected = 0;
  for (int v = 8; v < 72; ++v)
    for (int u = 48; u < 56; ++u, ++strip) rejected += std::isnan(estimate(u, v)) || std::abs(estimate(u, v) - 8) < 0.5;
  EXPECT_GT(rejected, strip * 9 / 10) << "occluded pixels are invalid or keep the background's disparity";
}

}  // namespace
}  // namespace stereonav::stereo
