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

/// Birchfield-Tomasi's half-pixel interval of pixel x of a row (replicated borders), in doubled
/// units: the range of the intensity and its means with both neighbours.
struct BtInterval {
  int lo = 0, hi = 0;
};
inline BtInterval btInterval(const std::uint8_t* row, int x, int width) {
  const int c = 2 * row[x];
  const int m = row[std::max(x - 1, 0)] + row[x];
  const int p = row[x] + row[std::min(x + 1, width - 1)];
  return {std::min({c, m, p}), std::max({c, m, p})};
}

/// Birchfield-Tomasi's dissimilarity from the doubled intensities and intervals of a left and a right
/// pixel: the distance of each intensity to the other's interval, the smaller of the two, halved and
/// rounded down: 0..255.
inline int btCost(int left2, BtInterval left, int right2, BtInterval right) {
  const int d_left = std::max({0, left2 - right.hi, right.lo - left2});
  const int d_right = std::max({0, right2 - left.hi, left.lo - right2});
  return std::min(d_left, d_right) / 2;
}

/// Birchfield-Tomasi's dissimilarity of left pixel u and right pixel j in one row.
inline int birchfieldTomasi(const std::uint8_t* left_row, const std::uint8_t* right_row, int width, int u, int j) {
  return btCost(2 * left_row[u], btInterval(left_row, u, width), 2 * right_row[j], btInterval(right_row, j, width));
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

/// Writes one pixel's result by finishSgmPixel's rules: the disparity or NaN, and the integer winner
/// for the speckle filter (-1 = invalid). k_max < 0: no candidate, invalid.
template <typename Sum>
void storeSgmPixel(const SgmMatcherOptions& o, int k_max, int k_best, Sum sum, int second_best, int right_k,
                   std::int16_t& out_int, float& out) {
  out = finishSgmPixel(o, k_max, k_best, sum, second_best, right_k);
  out_int = std::isnan(out) ? std::int16_t{-1} : static_cast<std::int16_t>(o.min_disparity_px + k_best);
}

}  // namespace stereonav::stereo::detail
