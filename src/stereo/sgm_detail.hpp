#pragma once
// Private to the stereo module: what SgmMatcher and its reference share, so that both apply one
// definition of the matching cost and of the winner rules.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "stereonav/stereo/sgm_matcher.hpp"

namespace stereonav::stereo::detail {

/// Census cost: the Hamming distance of two census words.
inline int censusCost(std::uint64_t a, std::uint64_t b) { return std::popcount(a ^ b); }

/// Birchfield-Tomasi's dissimilarity of left pixel u and right pixel j in one row (replicated
/// borders): the distance of each intensity to the other image's half-pixel interval, the smaller of
/// the two. Computed in doubled units (integers), returned halved, rounded down: 0..255.
inline int birchfieldTomasi(const std::uint8_t* left_row, const std::uint8_t* right_row, int width, int u, int j) {
  const auto interval = [width](const std::uint8_t* row, int x, int& lo, int& hi) {
    const int c = 2 * row[x];
    const int m = row[std::max(x - 1, 0)] + row[x];
    const int p = row[x] + row[std::min(x + 1, width - 1)];
    lo = std::min({c, m, p});
    hi = std::max({c, m, p});
  };
  int lo_r, hi_r, lo_l, hi_l;
  interval(right_row, j, lo_r, hi_r);
  interval(left_row, u, lo_l, hi_l);
  const int il = 2 * left_row[u], ir = 2 * right_row[j];
  const int d_left = std::max({0, il - hi_r, lo_r - il});
  const int d_right = std::max({0, ir - hi_l, lo_l - ir});
  return std::min(d_left, d_right) / 2;
}

/// P2 at an intensity step |dI| between a path's previous pixel and this one (T = 0: constant).
inline int adaptedP2(const SgmMatcherOptions& o, int intensity_step) {
  if (o.p2_intensity_step <= 0) return o.p2;
  return std::max(o.p1, o.p2 * o.p2_intensity_step / std::max(o.p2_intensity_step, intensity_step));
}

/// The winner rules on one pixel's aggregated sums S(k), k in [0, k_max] (the candidates; k_max < 0:
/// none). `sum(k)` reads S; `right_winner` is the right view's winner k at column u - d (or -1 when
/// the left-right check is off). Returns the disparity or NaN.
template <typename Sum>
float finishSgmPixel(const SgmMatcherOptions& o, int k_max, int k_best, Sum sum, int second_best, int right_k) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  if (k_max < 0) return kNaN;
  const long best = sum(k_best);
  if (o.uniqueness_ratio_pct > 0 && second_best >= 0 &&
      !(100L * second_best > best * (100L + o.uniqueness_ratio_pct))) {
    return kNaN;
  }
  if (o.lr_max_diff_px >= 0 && std::abs(right_k - k_best) > o.lr_max_diff_px) return kNaN;
  float d = static_cast<float>(o.min_disparity_px + k_best);
  if (o.subpixel && k_best > 0 && k_best < k_max) {
    const long sm = sum(k_best - 1), sp = sum(k_best + 1);
    const long denom = sm + sp - 2 * best;
    if (denom > 0) d += static_cast<float>(sm - sp) / static_cast<float>(2 * denom);
  }
  return d;
}

}  // namespace stereonav::stereo::detail
