// The products of a match and the hint that the disparity range is too small for the scene.
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/stereo/stereo_products.hpp"

namespace stereonav::stereo {
namespace {

/// A smooth texture (its SAD costs fall steadily towards the true disparity), the right view the
/// left one shifted by `shift_px`.
std::pair<ImageU8, ImageU8> smoothPair(int w, int h, int shift_px) {
  const auto grey = [](int u, int v) {
    return static_cast<std::uint8_t>(128 + 50 * std::sin(u / 17.0) + 40 * std::sin(v / 13.0 + u / 29.0));
  };
  ImageU8 left(w, h), right(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      left(u, v) = grey(u, v);
      right(u, v) = grey(u + shift_px, v);
    }
  return {left, right};
}

TEST(RangeEndShare, ASceneNearerThanTheRangePilesItsWinnersAtTheEnd) {
  MatcherOptions o;
  o.setRange(0, 32);
  for (const MatcherKind kind : {MatcherKind::kSad, MatcherKind::kSgm}) {
    o.kind = kind;
    SCOPED_TRACE(o.describe());
    const auto [near_left, near_right] = smoothPair(240, 80, 44);  // beyond 0..31
    const StereoProducts beyond = runStereo(near_left, near_right, ImageRgb8{}, o, std::nullopt);
    EXPECT_GT(rangeEndShare(beyond.disparity, 0, 32), 0.5);
    const auto [in_left, in_right] = smoothPair(240, 80, 12);
    const StereoProducts within = runStereo(in_left, in_right, ImageRgb8{}, o, std::nullopt);
    EXPECT_LT(rangeEndShare(within.disparity, 0, 32), 0.01);
  }
}

TEST(RangeEndShare, CountsOnlyMatchedPixelsAndTheLastTwoDisparities) {
  DisparityImage d(4, 1);
  d(0, 0) = 10.0f;
  d(1, 0) = 14.0f;  // the range 0..15's last two: 14 and 15
  d(2, 0) = 15.0f;
  d(3, 0) = std::nanf("");
  EXPECT_DOUBLE_EQ(rangeEndShare(d, 0, 16), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(rangeEndShare(d, 8, 16), 0.0);  // 8..23
  EXPECT_DOUBLE_EQ(rangeEndShare(DisparityImage(2, 2, std::nanf("")), 0, 16), 0.0);
}

}  // namespace
}  // namespace stereonav::stereo
