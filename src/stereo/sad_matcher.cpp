// §III.A, eq. 9: SAD block matching. The cost volume is computed one image row at a time, one
// disparity at a time, in a [disparity][column] layout so that every inner loop runs over contiguous
// columns and the compiler vectorises it (no intrinsics: the same code serves x86 and ARM robots):
//   column sums  C_d(u)   = sum over the m rows of the window of |L(u) - R(u - d)|, updated incrementally
//                           from row to row (add the entering row, subtract the leaving one);
//   window sums  S_d(u)   = sum over m consecutive C_d, by doubling (log2 m passes);
//   winners      left view: argmin_d S_d(u); right view: argmin_d S_d(u_r + d), from the same volume.
// Rows are split into bands, one per thread.
#include "stereonav/stereo/sad_matcher.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"
#include "matcher_common.hpp"
#include "sad_detail.hpp"

namespace stereonav::stereo {

std::string_view toString(Prefilter p) { return p == Prefilter::kXSobel ? "xsobel" : "none"; }

std::optional<Prefilter> prefilterFromString(std::string_view s) {
  if (s == "xsobel") return Prefilter::kXSobel;
  if (s == "none") return Prefilter::kNone;
  return std::nullopt;
}

void SadMatcherOptions::validate() const {
  detail::validateDisparityRange(min_disparity_px, num_disparities, 1024);
  requireThat(block_size >= 3 && block_size % 2 == 1, "block_size", block_size, "odd and >= 3");
  requireThat(block_size <= 255, "block_size", block_size, "<= 255");
  requireInRange("prefilter_cap", prefilter_cap, 1, 63);
  requireThat(texture_threshold >= 0, "texture_threshold", texture_threshold, ">= 0 (0 = off)");
  requireInRange("uniqueness_ratio_pct", uniqueness_ratio_pct, 0, 100);
  requireThat(speckle_window_px >= 0, "speckle_window_px", speckle_window_px, ">= 0 (0 = off)");
  requireThat(speckle_range_px >= 0, "speckle_range_px", speckle_range_px, ">= 0");
  requireInRange("threads", threads, 0, 256);
}

void SadMatcherOptions::validateFor(int width_px, int height_px) const {
  validate();
  requireThat(block_size <= std::min(width_px, height_px), "block_size", block_size,
              fmt::format("no larger than the image ({}x{})", width_px, height_px));
  detail::validateRangeFits(min_disparity_px, num_disparities, width_px);
}

void prefilterXSobel(const ImageU8& image, int cap, ImageU8& out) {
  const int w = image.width(), h = image.height();
  if (!sameSize(out, image)) out = ImageU8(w, h);
  const auto clampCap = [cap](int v) { return static_cast<std::uint8_t>(std::clamp(v, -cap, cap) + cap); };
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* __restrict r0 = image.row(std::max(v - 1, 0));
    const std::uint8_t* __restrict r1 = image.row(v);
    const std::uint8_t* __restrict r2 = image.row(std::min(v + 1, h - 1));
    std::uint8_t* __restrict dst = out.row(v);
    const auto at = [&](int u) {
      const int ul = std::max(u - 1, 0), ur = std::min(u + 1, w - 1);
      return (r0[ur] - r0[ul]) + 2 * (r1[ur] - r1[ul]) + (r2[ur] - r2[ul]);
    };
    dst[0] = clampCap(at(0));
    for (int u = 1; u < w - 1; ++u) {
      const int g = (r0[u + 1] - r0[u - 1]) + 2 * (r1[u + 1] - r1[u - 1]) + (r2[u + 1] - r2[u - 1]);
      dst[u] = static_cast<std::uint8_t>(std::min(std::max(g, -cap), cap) + cap);
    }
    if (w > 1) dst[w - 1] = clampCap(at(w - 1));
  }
}

namespace detail {
namespace {

void padInto(const ImageU8& image, int left, int right, int top, int bottom, PaddedImage& p) {
  p.pad_left = left;
  p.pad_top = top;
  p.stride = image.width() + left + right;
  p.data.resize(static_cast<std::size_t>(p.stride) * static_cast<std::size_t>(image.height() + top + bottom));
  for (int v = -top; v < image.height() + bottom; ++v) {
    const std::uint8_t* src = image.row(std::clamp(v, 0, image.height() - 1));
    std::uint8_t* dst = p.data.data() + static_cast<std::size_t>(v + top) * static_cast<std::size_t>(p.stride);
    std::fill_n(dst, left, src[0]);
    std::copy_n(src, image.width(), dst + left);
    std::fill_n(dst + left + image.width(), right, src[image.width() - 1]);
  }
}

/// The widest vector register the build targets (a wider vector type would change the ABI).
#if defined(__AVX512F__)
constexpr int kVectorBytes = 64;
#elif defined(__AVX2__)
constexpr int kVectorBytes = 32;
#else
constexpr int kVectorBytes = 16;  // SSE2 on any x86-64, NEON on ARM
#endif

/// Lanes per register block of the winner sweeps: one vector register of costs.
template <typename Cost>
constexpr int kLanes = kVectorBytes / static_cast<int>(sizeof(Cost));

/// Per-band scratch, kept from call to call.
template <typename Cost>
struct BandBuffers {
  std::vector<Cost> colsum, cost, partial, best, second;
  std::vector<std::vector<Cost>> levels;
  std::vector<std::int16_t> best_k, best_right_k;
  std::vector<std::int32_t> tex_colsum, tex_sum;
  std::vector<std::vector<std::int32_t>> tex_levels;

  std::size_t cost_stride = 0;  ///< cost row length: w, then kMax up to the right sweep's reach

  void resize(int w, int wc, int nd, int max_disp) {
    const auto W = static_cast<std::size_t>(w), WC = static_cast<std::size_t>(wc), ND = static_cast<std::size_t>(nd);
    constexpr auto L = static_cast<std::size_t>(kLanes<Cost>);
    const std::size_t W_blocks = (W + L - 1) / L * L;  // whole register blocks
    const std::size_t stride = W_blocks + static_cast<std::size_t>(max_disp) + L;
    colsum.resize(ND * WC);
    if (stride != cost_stride || cost.size() != ND * stride) {
      cost_stride = stride;
      cost.assign(ND * stride, std::numeric_limits<Cost>::max());
    }
    levels.resize(8);
    for (auto& l : levels) l.resize(WC);
    tex_levels.resize(8);
    for (auto& l : tex_levels) l.resize(WC);
    partial.resize(WC);
    best.resize(W_blocks);
    second.resize(W_blocks);
    best_k.resize(W_blocks);
    best_right_k.resize(W_blocks);
    tex_colsum.resize(WC);
    tex_sum.resize(W);
  }
};

/// |a - b| in 8 bits, so the vectoriser keeps 8-bit lanes (max - min never wraps).
inline std::uint8_t absDiff(std::uint8_t a, std::uint8_t b) {
  return static_cast<std::uint8_t>(std::max(a, b) - std::min(a, b));
}

/// Column sums of one disparity: colsum[i] += |L_in - R_in| - |L_out - R_out| for one row entering
/// and one leaving the window (l_out null while the window is first filled).
template <typename Cost>
void slideColumnSums(const std::uint8_t* __restrict l_in, const std::uint8_t* __restrict r_in,
                     const std::uint8_t* __restrict l_out, const std::uint8_t* __restrict r_out, int len,
                     Cost* __restrict colsum) {
  if (l_out == nullptr) {
    for (int i = 0; i < len; ++i) colsum[i] = static_cast<Cost>(colsum[i] + absDiff(l_in[i], r_in[i]));
    return;
  }
  // Modular arithmetic: exact, because the true column sum never leaves Cost's range.
  for (int i = 0; i < len; ++i) {
    colsum[i] = static_cast<Cost>(colsum[i] + static_cast<Cost>(absDiff(l_in[i], r_in[i])) -
                                  static_cast<Cost>(absDiff(l_out[i], r_out[i])));
  }
}

/// Window sums of one disparity of one row (S_d(u), eq. 9) from its column sums, into c[0, w).
/// kA x kB (+ kRem) splits the m-wide window into two passes of few loads each; kA == 0 means
/// "any m" (by doubling). Columns whose match would leave the right image (u < d) get the
/// largest cost, so they never win.
template <typename Cost, int kA, int kB, int kRem>
void windowCosts(const Cost* __restrict colsum, Cost* __restrict partial, int w, int block, int d,
                 std::vector<std::vector<Cost>>& levels, Cost* __restrict c) {
  if constexpr (kA == 0) {
    windowSums<Cost>(colsum, w, block, levels, c);
  } else {
    if constexpr (kA > 1) {
      const int len = w + (kB - 1) * kA;
      for (int u = 0; u < len; ++u) {
        Cost s = colsum[u];
        for (int i = 1; i < kA; ++i) s = static_cast<Cost>(s + colsum[u + i]);
        partial[u] = s;
      }
    }
    const Cost* __restrict pa = kA > 1 ? partial : colsum;
    for (int u = 0; u < w; ++u) {
      Cost x = pa[u];
      for (int j = 1; j < kB; ++j) x = static_cast<Cost>(x + pa[u + j * kA]);
      for (int i = 0; i < kRem; ++i) x = static_cast<Cost>(x + colsum[u + kA * kB + i]);
      c[u] = x;
    }
  }
  std::fill_n(c, std::min(d, w), std::numeric_limits<Cost>::max());
}

template <typename Cost>
using WindowKernel = void (*)(const Cost*, Cost*, int, int, int, std::vector<std::vector<Cost>>&, Cost*);

/// The window kernel unrolled for common block sizes, or the generic one.
template <typename Cost>
WindowKernel<Cost> selectWindowKernel(int block) {
  switch (block) {
    case 3: return &windowCosts<Cost, 1, 3, 0>;
    case 5: return &windowCosts<Cost, 2, 2, 1>;
    case 7: return &windowCosts<Cost, 2, 3, 1>;
    case 9: return &windowCosts<Cost, 3, 3, 0>;
    case 11: return &windowCosts<Cost, 3, 3, 2>;
    case 13: return &windowCosts<Cost, 3, 4, 1>;
    case 15: return &windowCosts<Cost, 3, 5, 0>;
    default: return &windowCosts<Cost, 0, 0, 0>;
  }
}

/// A register of kLanes costs (GCC/Clang vector extensions: portable SIMD, lowered to AVX-512,
/// AVX2, SSE or NEON by the compiler). Lane-wise +, <, and ?: on masks.
template <typename Cost>
struct Lanes {
  using V [[gnu::vector_size(kVectorBytes)]] = Cost;
  static V load(const Cost* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static void store(Cost* p, V v) { std::memcpy(p, &v, sizeof v); }
  static V splat(Cost x) { return V{} + x; }
  static V min(V a, V b) { return a < b ? a : b; }
};

/// Left-view winner, and (kUniqueness) the lowest cost at a disparity not adjacent to it, for the
/// columns [b, b + kLanes): a sweep over the disparities with the running state in registers.
/// `cost` rows hold kMax beyond column w, so no tail handling is needed.
template <typename Cost, bool kUniqueness>
void leftWinners(const Cost* __restrict cost, std::size_t stride, int nd, int b, Cost* __restrict best_out,
                 std::int16_t* __restrict best_k_out, Cost* __restrict second_out) {
  using S = Lanes<Cost>;
  using V = typename S::V;
  const V kMax = S::splat(std::numeric_limits<Cost>::max());
  V best = kMax, second = kMax, far_min = kMax;  // far_min: lowest cost at indices <= k - 2
  V best_k = S::splat(0);
  for (int k = 0; k < nd; ++k) {
    const V x = S::load(cost + static_cast<std::size_t>(k) * stride + b);
    const auto better = x < best;
    if constexpr (kUniqueness) {
      if (k >= 2) {
        // When the winner moves to k, the non-adjacent minimum is the minimum over k' <= k - 2;
        // otherwise x counts when it lies beyond best_k + 1.
        far_min = S::min(far_min, S::load(cost + static_cast<std::size_t>(k - 2) * stride + b));
        const V sec = best_k < S::splat(static_cast<Cost>(k - 1)) ? S::min(second, x) : second;
        second = better ? far_min : sec;
      }
    }
    best = better ? x : best;
    best_k = better ? S::splat(static_cast<Cost>(k)) : best_k;
  }
  S::store(best_out + b, best);
  if constexpr (kUniqueness) S::store(second_out + b, second);
  for (int i = 0; i < kLanes<Cost>; ++i) best_k_out[b + i] = static_cast<std::int16_t>(best_k[i]);
}

/// Right-view winner for the right columns [b, b + kLanes), from the same cost volume:
/// the right pixel ur matches the left pixel ur + d.
template <typename Cost>
void rightWinners(const Cost* __restrict cost, std::size_t stride, int nd, int min_disp, int b,
                  std::int16_t* __restrict best_k_out) {
  using S = Lanes<Cost>;
  using V = typename S::V;
  V best = S::splat(std::numeric_limits<Cost>::max());
  V best_k = S::splat(0);
  for (int k = 0; k < nd; ++k) {
    const V x = S::load(cost + static_cast<std::size_t>(k) * stride + b + min_disp + k);
    const auto better = x < best;
    best = better ? x : best;
    best_k = better ? S::splat(static_cast<Cost>(k)) : best_k;
  }
  for (int i = 0; i < kLanes<Cost>; ++i) best_k_out[b + i] = static_cast<std::int16_t>(best_k[i]);
}

template <typename Cost>
void matchBand(const PaddedImage& left, const PaddedImage& right, const PaddedImage* texture, const BandParams& p,
               int v_begin, int v_end, BandBuffers<Cost>& buf, std::int16_t* disp_int, float* disp_sub) {
  const int w = p.width, r = p.radius, nd = p.num_disp;
  const int wc = w + 2 * r;  // column-sum length: columns [-r, w + r)
  buf.resize(w, wc, nd, p.min_disp + nd - 1);
  std::fill(buf.colsum.begin(), buf.colsum.end(), Cost{0});
  std::fill(buf.tex_colsum.begin(), buf.tex_colsum.end(), 0);
  const std::size_t stride = buf.cost_stride;
  const WindowKernel<Cost> window_kernel = selectWindowKernel<Cost>(p.block);

  // Slides the window down: row v_in enters, row v_out leaves (none while first filling).
  const auto slide = [&](int v_in, int v_out) {
    const bool leaving = v_out >= v_begin - r;
    const std::uint8_t* l_in = left.row(v_in) - r;
    const std::uint8_t* l_out = leaving ? left.row(v_out) - r : nullptr;
    for (int k = 0; k < nd; ++k) {
      const int d = p.min_disp + k;
      slideColumnSums<Cost>(l_in, right.row(v_in) - r - d, l_out, leaving ? right.row(v_out) - r - d : nullptr, wc,
                            buf.colsum.data() + static_cast<std::size_t>(k) * wc);
    }
    if (texture) {
      const std::uint8_t* t_in = texture->row(v_in) - r;
      const std::uint8_t* t_out = leaving ? texture->row(v_out) - r : nullptr;
      for (int i = 0; i < wc; ++i) buf.tex_colsum[static_cast<std::size_t>(i)] += t_in[i] - (t_out ? t_out[i] : 0);
    }
  };
  for (int v = v_begin - r; v <= v_begin + r; ++v) slide(v, v_begin - 2 * r - 2);

  for (int v = v_begin; v < v_end; ++v) {
    if (v > v_begin) slide(v + r, v - r - 1);
    // Phase 1: the cost volume of this row, one disparity at a time.
    for (int k = 0; k < nd; ++k) {
      window_kernel(buf.colsum.data() + static_cast<std::size_t>(k) * wc, buf.partial.data(), w, p.block,
                    p.min_disp + k, buf.levels, buf.cost.data() + static_cast<std::size_t>(k) * stride);
    }
    // Phase 2: winners, a block of columns at a time, the running minima held in registers.
    constexpr int L = kLanes<Cost>;
    for (int b = 0; b < w; b += L) {
      if (p.uniqueness_pct > 0) {
        leftWinners<Cost, true>(buf.cost.data(), stride, nd, b, buf.best.data(), buf.best_k.data(), buf.second.data());
      } else {
        leftWinners<Cost, false>(buf.cost.data(), stride, nd, b, buf.best.data(), buf.best_k.data(), nullptr);
      }
      if (p.lr_max_diff >= 0) rightWinners<Cost>(buf.cost.data(), stride, nd, p.min_disp, b, buf.best_right_k.data());
    }
    if (texture) windowSums<std::int32_t>(buf.tex_colsum.data(), w, p.block, buf.tex_levels, buf.tex_sum.data());

    std::int16_t* out_int = disp_int + static_cast<std::size_t>(v) * w;
    float* out_sub = disp_sub + static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      const auto U = static_cast<std::size_t>(u);
      const int k = buf.best_k[U];
      const int d = p.min_disp + k;
      // (u - d < 0 only for a pixel without candidates, which finishPixel rejects anyway.)
      const int right_disp =
          p.lr_max_diff >= 0 && u >= d ? p.min_disp + buf.best_right_k[static_cast<std::size_t>(u - d)] : 0;
      const auto around = [&] {
        return std::pair{buf.cost[static_cast<std::size_t>(k - 1) * stride + U],
                         buf.cost[static_cast<std::size_t>(k + 1) * stride + U]};
      };
      finishPixel<Cost>(p, buf.best[U], d, texture ? buf.tex_sum[U] : 0, buf.second[U], right_disp, around, out_int[u],
                        out_sub[u]);
    }
  }
}


}  // namespace

struct MatcherWorkspace {
  ImageU8 left_filtered, right_filtered, gradient;
  PaddedImage left, right, texture;
  std::vector<std::int16_t> disp_int;
  cv::Mat speckle_buffer;  // cv::filterSpeckles' scratch, kept to avoid an allocation per frame
  std::vector<BandBuffers<std::uint16_t>> narrow;
  std::vector<BandBuffers<std::uint32_t>> wide;
  std::vector<Avx512Buffers> avx512;
};

}  // namespace detail

SadMatcher::SadMatcher(SadMatcherOptions options)
    : options_(options), workspace_(std::make_unique<detail::MatcherWorkspace>()) {
  options_.validate();
}
SadMatcher::~SadMatcher() = default;
SadMatcher::SadMatcher(SadMatcher&&) noexcept = default;
SadMatcher& SadMatcher::operator=(SadMatcher&&) noexcept = default;

DisparityImage SadMatcher::compute(const ImageU8& left, const ImageU8& right, MatchTimings* timings) {
  DisparityImage disparity;
  compute(left, right, disparity, timings);
  return disparity;
}

void SadMatcher::compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity,
                         MatchTimings* timings) {
  using namespace detail;
  requireStereoPair(left, right);
  const SadMatcherOptions& o = options_;
  o.validateFor(left.width(), left.height());
  MatcherWorkspace& ws = *workspace_;
  const int w = left.width(), h = left.height();

  auto t0 = std::chrono::steady_clock::now();
  const bool sobel = o.prefilter == Prefilter::kXSobel;
  const bool use_texture = o.texture_threshold > 0;
  const int r = o.block_size / 2;
  const int max_disp = o.min_disparity_px + o.num_disparities - 1;
  if (sobel) {
    prefilterXSobel(left, o.prefilter_cap, ws.left_filtered);
    prefilterXSobel(right, o.prefilter_cap, ws.right_filtered);
  }
  padInto(sobel ? ws.left_filtered : left, r, r, r, r + 1, ws.left);
  // Left padding of the right image: the window plus the largest disparity any kernel's lanes reach.
  BandParams p;
  p.min_disp = o.min_disparity_px;
  p.num_disp = o.num_disparities;
  padInto(sobel ? ws.right_filtered : right, r + std::max(max_disp, topLaneDisparity(p)), r, r, r + 1, ws.right);
  if (use_texture) {  // texture measure: |x-gradient|, capped
    if (!sobel) prefilterXSobel(left, o.prefilter_cap, ws.left_filtered);
    if (!sameSize(ws.gradient, left)) ws.gradient = ImageU8(w, h);
    const std::uint8_t* src = ws.left_filtered.data();
    std::uint8_t* dst = ws.gradient.data();
    const int cap = o.prefilter_cap;
    for (std::size_t i = 0; i < ws.gradient.size(); ++i) dst[i] = static_cast<std::uint8_t>(std::abs(src[i] - cap));
    padInto(ws.gradient, r, r, r, r + 1, ws.texture);
  }
  if (timings) timings->prefilter_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  p.width = w;
  p.height = h;
  p.radius = r;
  p.block = o.block_size;
  p.min_disp = o.min_disparity_px;
  p.num_disp = o.num_disparities;
  p.uniqueness_pct = o.uniqueness_ratio_pct;
  p.lr_max_diff = o.lr_max_diff_px;
  p.texture_threshold = o.texture_threshold;
  p.subpixel = o.subpixel;

  ws.disp_int.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  if (!sameSize(disparity, left)) disparity = DisparityImage(w, h);
  const int threads = bandThreads(o.threads, h);
  const long long max_cost = static_cast<long long>(o.block_size) * o.block_size * o.maxAbsDifference();
  const bool narrow = max_cost < std::numeric_limits<std::uint16_t>::max();
  const bool avx512 = o.kernel == MatcherKernel::kAuto && avx512KernelUsable(p, max_cost);
  if (avx512) ws.avx512.resize(static_cast<std::size_t>(threads));
  else if (narrow) ws.narrow.resize(static_cast<std::size_t>(threads));
  else ws.wide.resize(static_cast<std::size_t>(threads));
  const PaddedImage* texture = use_texture ? &ws.texture : nullptr;
  const auto runBand = [&](int band) {
    const int v0 = h * band / threads, v1 = h * (band + 1) / threads;
    const auto b = static_cast<std::size_t>(band);
    if (avx512) matchBandAvx512(ws.left, ws.right, texture, p, v0, v1, ws.avx512[b], ws.disp_int.data(), disparity.data());
    else if (narrow) matchBand(ws.left, ws.right, texture, p, v0, v1, ws.narrow[b], ws.disp_int.data(), disparity.data());
    else matchBand(ws.left, ws.right, texture, p, v0, v1, ws.wide[b], ws.disp_int.data(), disparity.data());
  };
  if (threads == 1) {
    runBand(0);
  } else {
    std::vector<std::jthread> workers;
    workers.reserve(static_cast<std::size_t>(threads - 1));
    for (int i = 1; i < threads; ++i) workers.emplace_back(runBand, i);
    runBand(0);
  }
  if (timings) timings->matching_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (o.speckle_window_px > 0) {
    removeSpeckles(ws.disp_int, w, h, o.speckle_window_px, o.speckle_range_px, ws.speckle_buffer, disparity);
  }
  if (timings) timings->speckle_ms = msSince(t0);
}

}  // namespace stereonav::stereo
