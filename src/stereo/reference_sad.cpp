#include "stereonav/stereo/reference_sad.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include "stereonav/core/error.hpp"

namespace stereonav::stereo {
namespace {

int at(const ImageU8& im, int u, int v) {
  return im(std::clamp(u, 0, im.width() - 1), std::clamp(v, 0, im.height() - 1));
}

/// eq. 9 for one pixel and one disparity.
long sad(const ImageU8& left, const ImageU8& right, int u, int v, int d, int r) {
  long sum = 0;
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) sum += std::abs(at(left, u + i, v + j) - at(right, u + i - d, v + j));
  return sum;
}

}  // namespace

DisparityImage referenceMatch(const ImageU8& left_in, const ImageU8& right_in, const SadMatcherOptions& o) {
  STEREONAV_CHECK(sameSize(left_in, right_in), "reference matcher needs images of the same size");
  o.validateFor(left_in.width(), left_in.height());
  const bool sobel = o.prefilter == Prefilter::kXSobel;
  const ImageU8 left = sobel ? prefilterXSobel(left_in, o.prefilter_cap) : left_in;
  const ImageU8 right = sobel ? prefilterXSobel(right_in, o.prefilter_cap) : right_in;
  const ImageU8 gradient = prefilterXSobel(left_in, o.prefilter_cap);
  const int w = left.width(), h = left.height(), r = o.block_size / 2;
  const int d_min = o.min_disparity_px, d_end = o.min_disparity_px + o.num_disparities;
  constexpr long kNone = std::numeric_limits<long>::max();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

  DisparityImage out(w, h, kNaN);
  std::vector<long> costs(static_cast<std::size_t>(w) * static_cast<std::size_t>(d_end));  // [u][d] of one row
  const auto cost = [&](int u, int d) -> long& { return costs[static_cast<std::size_t>(u) * d_end + d]; };
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u)
      for (int d = d_min; d < d_end; ++d) cost(u, d) = u - d >= 0 ? sad(left, right, u, v, d, r) : kNone;
    for (int u = 0; u < w; ++u) {
      int best_d = -1;
      for (int d = d_min; d < d_end; ++d)
        if (cost(u, d) != kNone && (best_d < 0 || cost(u, d) < cost(u, best_d))) best_d = d;
      if (best_d < 0) continue;
      const long best = cost(u, best_d);
      if (o.texture_threshold > 0) {
        long texture = 0;
        for (int j = -r; j <= r; ++j)
          for (int i = -r; i <= r; ++i) texture += std::abs(at(gradient, u + i, v + j) - o.prefilter_cap);
        if (texture < o.texture_threshold) continue;
      }
      if (o.uniqueness_ratio_pct > 0) {
        bool unique = true;
        for (int d = d_min; d < d_end; ++d) {
          if (std::abs(d - best_d) > 1 && cost(u, d) != kNone &&
              100 * cost(u, d) <= best * (100 + o.uniqueness_ratio_pct)) {
            unique = false;
          }
        }
        if (!unique) continue;
      }
      if (o.lr_max_diff_px >= 0) {
        const int ur = u - best_d;
        int right_d = -1;
        for (int d = d_min; d < d_end && ur + d < w; ++d)
          if (right_d < 0 || cost(ur + d, d) < cost(ur + right_d, right_d)) right_d = d;
        if (std::abs(right_d - best_d) > o.lr_max_diff_px) continue;
      }
      float d_out = static_cast<float>(best_d);
      if (o.subpixel && best_d - 1 >= d_min && best_d + 1 < d_end && cost(u, best_d - 1) != kNone &&
          cost(u, best_d + 1) != kNone) {
        // Equiangular fit (Shimizu & Okutomi): offset = (c- - c+) / (2 (max(c-, c+) - c0)).
        const long cm = cost(u, best_d - 1), cp = cost(u, best_d + 1);
        const long denom = 2 * (std::max(cm, cp) - best);
        if (denom > 0) d_out += static_cast<float>(cm - cp) / static_cast<float>(denom);
      }
      out(u, v) = d_out;
    }
  }
  return out;
}

DisparityImage referenceSad(const ImageU8& left, const ImageU8& right, int min_disparity_px, int num_disparities,
                            int block_size) {
  const SadMatcherOptions o = SadMatcherOptions::equation9Only(min_disparity_px, num_disparities, block_size);
  return referenceMatch(left, right, o);
}

}  // namespace stereonav::stereo
