#pragma once
// What the matchers' tests share: random pairs with a known shift, and exact comparison of two
// disparity images (the fast kernels against their plain-loop references).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "stereonav/core/image.hpp"
#include "stereonav/core/rng.hpp"
#include "test_support.hpp"

namespace stereonav::test {

/// A random pair where the right view is the left one shifted by `shift` plus noise, so that the
/// winners are meaningful and the filters have something to keep and to reject.
inline std::pair<ImageU8, ImageU8> shiftedRandomPair(int w, int h, int shift, std::uint64_t seed) {
  ImageU8 left = randomImage(w, h, seed);
  ImageU8 right(w, h);
  Rng rng(seed + 99);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int src = std::min(u + shift, w - 1);
      const int noisy = left(src, v) + static_cast<int>(rng.normal(0, 12));
      right(u, v) = static_cast<std::uint8_t>(std::clamp(noisy, 0, 255));
    }
  return {left, right};
}

inline void expectSameDisparity(const DisparityImage& fast, const DisparityImage& ref, const std::string& what) {
  ASSERT_TRUE(sameSize(fast, ref));
  int mismatches = 0;
  for (int v = 0; v < ref.height(); ++v)
    for (int u = 0; u < ref.width(); ++u) {
      const float a = fast(u, v), b = ref(u, v);
      const bool same = (std::isnan(a) && std::isnan(b)) || std::abs(a - b) <= 1e-5f;
      if (!same && ++mismatches <= 5) ADD_FAILURE() << what << ": at (" << u << "," << v << ") fast " << a << " ref " << b;
    }
  EXPECT_EQ(mismatches, 0) << what;
}

}  // namespace stereonav::test
