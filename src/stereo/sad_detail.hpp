#pragma once
// Private to the stereo module: what the SAD matcher's kernels share.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

#include "stereonav/core/image.hpp"

namespace stereonav::stereo::detail {

constexpr std::int16_t kInvalid = -1;

/// A copy of an image with replicated borders, so that windows never need bounds checks.
struct PaddedImage {
  int pad_left = 0, pad_top = 0, stride = 0;
  std::vector<std::uint8_t> data;
  /// Pointer to column 0 of image row v (v may reach into the padding).
  const std::uint8_t* row(int v) const {
    return data.data() + static_cast<std::size_t>(v + pad_top) * static_cast<std::size_t>(stride) + pad_left;
  }
};

struct BandParams {
  int width = 0, height = 0, radius = 0, block = 0;
  int min_disp = 0, num_disp = 0;
  int uniqueness_pct = 0, lr_max_diff = -1, texture_threshold = 0;
  bool subpixel = false;
};

/// Sliding sums of `block` consecutive values, by doubling: out[u] = sum_{i<block} in[u + i].
template <typename Cost>
void windowSums(const Cost* __restrict in, int out_len, int block, std::vector<std::vector<Cost>>& levels,
                Cost* __restrict out) {
  // levels[b][u] = sum of 2^b values starting at u, for the lengths the decomposition needs.
  int top_bit = 0;
  while ((2 << top_bit) <= block) ++top_bit;
  const Cost* level_ptr[16];
  level_ptr[0] = in;
  for (int b = 1; b <= top_bit; ++b) {
    const int len = out_len + block - (1 << b);
    const Cost* __restrict prev = level_ptr[b - 1];
    Cost* __restrict cur = levels[static_cast<std::size_t>(b)].data();
    const int half = 1 << (b - 1);
    for (int u = 0; u < len; ++u) cur[u] = static_cast<Cost>(prev[u] + prev[u + half]);
    level_ptr[b] = cur;
  }
  // out = the top level at offset 0, plus the lower set bits of block at increasing offsets.
  const Cost* __restrict first = level_ptr[top_bit];
  for (int u = 0; u < out_len; ++u) out[u] = first[u];
  int offset = 1 << top_bit;
  for (int b = top_bit - 1; b >= 0; --b) {
    if (!(block & (1 << b))) continue;
    const Cost* __restrict part = level_ptr[b] + offset;
    for (int u = 0; u < out_len; ++u) out[u] = static_cast<Cost>(out[u] + part[u]);
    offset += 1 << b;
  }
}

/// The filters' verdict on one pixel's winner, and its output (both kernels). `winner_cost` is
/// kMax when the pixel had no candidate; `second_cost` the runner-up outside the winner's neighbours;
/// `right_disp` the right view's winner at column u - d; `costsAround()` returns the costs at d - 1
/// and d + 1 (kMax where not a candidate), asked for only when the subpixel fit needs them.
template <typename Cost, typename CostsAround>
inline void finishPixel(const BandParams& p, Cost winner_cost, int d, std::int32_t texture_sum, Cost second_cost,
                        int right_disp, CostsAround costsAround, std::int16_t& out_int, float& out_sub) {
  constexpr Cost kMax = std::numeric_limits<Cost>::max();
  bool valid = winner_cost != kMax;
  if (valid && p.texture_threshold > 0) valid = texture_sum >= p.texture_threshold;
  if (valid && p.uniqueness_pct > 0) {
    valid = 100ull * second_cost > static_cast<unsigned long long>(winner_cost) *
                                       static_cast<unsigned long long>(100 + p.uniqueness_pct);
  }
  if (valid && p.lr_max_diff >= 0) valid = std::abs(right_disp - d) <= p.lr_max_diff;
  if (!valid) {
    out_int = kInvalid;
    out_sub = std::numeric_limits<float>::quiet_NaN();
    return;
  }
  float refined = static_cast<float>(d);
  if (p.subpixel && d > p.min_disp && d < p.min_disp + p.num_disp - 1) {
    const auto [cm, cp] = costsAround();
    if (cm != kMax && cp != kMax) {
      // Equiangular fit (Shimizu & Okutomi): two lines of equal and opposite slope through the costs.
      const float denom = 2.0f * static_cast<float>(std::max(cm, cp) - winner_cost);
      if (denom > 0.0f) refined += (static_cast<float>(cm) - static_cast<float>(cp)) / denom;
    }
  }
  out_int = static_cast<std::int16_t>(d);
  out_sub = refined;
}

/// Scratch of the AVX-512 kernel, kept from call to call.
struct Avx512Buffers {
  std::vector<std::uint16_t> colsum;          ///< [column][lane]: vertical window sums, lanes = disparities
  std::vector<std::uint16_t> right_disp;  ///< right-view winners, indexed by right column + d_top
  std::vector<std::uint16_t> best_cost, second_cost, cost_minus, cost_plus;  ///< per column of one row
  std::vector<std::int16_t> best_disp;
  std::vector<std::int32_t> tex_colsum, tex_sum;
  std::vector<std::vector<std::int32_t>> tex_levels;
};

/// Lanes of the AVX-512 kernel's disparity vectors, and the most disparities it handles.
constexpr int kAvx512Lanes = 32;
constexpr int kAvx512MaxDisparities = 8 * kAvx512Lanes;

/// True when this build has the AVX-512 kernel and it can run these parameters (16-bit costs).
bool avx512KernelUsable(const BandParams& p, long long max_cost);

/// The [column][disparity] kernel: per pixel, all disparities of the window sum in AVX-512 registers,
/// slid along the row in O(1) per pixel; winners by horizontal minimum. Same results as matchBand.
/// `right` must be padded on the left by radius + the top lane's disparity (see rightPadding()).
void matchBandAvx512(const PaddedImage& left, const PaddedImage& right, const PaddedImage* texture,
                     const BandParams& p, int v_begin, int v_end, Avx512Buffers& buf, std::int16_t* disp_int,
                     float* disp_sub);

/// The disparity of the AVX-512 kernel's lane 0: the range rounded up to whole vectors.
inline int topLaneDisparity(const BandParams& p) {
  const int lanes = (p.num_disp + kAvx512Lanes - 1) / kAvx512Lanes * kAvx512Lanes;
  return p.min_disp + lanes - 1;
}

}  // namespace stereonav::stereo::detail
