// Semi-global matching (Hirschmüller 2008, eq. 13 for the paths). Two passes over the image: the
// first goes top-down, each row left to right, and aggregates the paths that arrive from the left
// and from above; the second goes bottom-up, right to left, with the paths from the right and from
// below, adds the first pass's sums of the row and picks the winners. Per pixel and path the
// recursion runs over all disparities at once ([column][disparity] layout, 16-bit lanes), in plain
// loops the compiler vectorises (the portable kernel) or in AVX-512 registers (sgm_kernel_avx512.cpp).
#include "stereonav/stereo/sgm_matcher.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "matcher_common.hpp"
#include "sgm_detail.hpp"
#include "sgm_kernel.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/memory.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::stereo {

std::string_view toString(MatchingCost c) { return c == MatchingCost::kCensus ? "census" : "bt"; }

std::optional<MatchingCost> matchingCostFromString(std::string_view s) {
  if (s == "census") return MatchingCost::kCensus;
  if (s == "bt") return MatchingCost::kBirchfieldTomasi;
  return std::nullopt;
}

void SgmMatcherOptions::validate() const {
  detail::validateDisparityRange(min_disparity_px, num_disparities, 256);
  requireThat(block_size >= 3 && block_size <= 7 && block_size % 2 == 1, "block_size", block_size,
              "odd, 3..7 (the census window: m^2 - 1 bits in 64)");
  requireThat(paths == 4 || paths == 8, "paths", paths, "4 or 8");
  requireThat(p1 >= 1, "p1", p1, ">= 1");
  requireThat(p2 >= p1, "p2", p2, fmt::format(">= p1 = {}", p1));
  requireThat(p2 + maxCost() <= detail::kSgmMaxPathCost, "p2", p2,
              fmt::format("<= {} (16-bit sums: p2 + the largest cost {} <= {})", detail::kSgmMaxPathCost - maxCost(),
                          maxCost(), detail::kSgmMaxPathCost));
  requireInRange("p2_intensity_step", p2_intensity_step, 0, 255);
  requireInRange("uniqueness_ratio_pct", uniqueness_ratio_pct, 0, 100);
  requireThat(speckle_window_px >= 0, "speckle_window_px", speckle_window_px, ">= 0 (0 = off)");
  requireThat(speckle_range_px >= 0, "speckle_range_px", speckle_range_px, ">= 0");
  requireInRange("threads", threads, 0, 256);
}

void SgmMatcherOptions::validateFor(int width_px, int height_px) const {
  validate();
  detail::validateRangeFits(min_disparity_px, num_disparities, width_px);
  requireThat(height_px >= 1, "image height", height_px, ">= 1");
}

void censusTransform(const ImageU8& image, int block_size, Image<std::uint64_t>& out) {
  const int w = image.width(), h = image.height(), r = block_size / 2;
  if (out.width() != w || out.height() != h) out = Image<std::uint64_t>(w, h);
  std::vector<std::uint8_t> padded(static_cast<std::size_t>(w + 2 * r));
  for (int v = 0; v < h; ++v) {
    std::uint64_t* __restrict code = out.row(v);
    std::fill_n(code, w, 0);
    const std::uint8_t* __restrict centre = image.row(v);
    for (int dv = -r; dv <= r; ++dv) {
      const std::uint8_t* src = image.row(std::clamp(v + dv, 0, h - 1));
      std::fill_n(padded.begin(), r, src[0]);
      std::copy_n(src, w, padded.begin() + r);
      std::fill_n(padded.begin() + r + w, r, src[w - 1]);
      for (int du = -r; du <= r; ++du) {
        if (du == 0 && dv == 0) continue;
        const std::uint8_t* __restrict p = padded.data() + r + du;
        for (int u = 0; u < w; ++u) code[u] = (code[u] << 1) | static_cast<std::uint64_t>(p[u] < centre[u]);
      }
    }
  }
}

namespace detail {
namespace {


/// 16-bit sums known to fit in 8 bits, and back (loops the compiler vectorises).
void narrowRow(const std::uint16_t* __restrict src, std::uint8_t* __restrict dst, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<std::uint8_t>(src[i]);
}
void widenRow(const std::uint8_t* __restrict src, std::uint16_t* __restrict dst, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) dst[i] = src[i];
}

}  // namespace

void costRow(const SgmMatcherOptions& o, const ImageU8& left, const ImageU8& right, const Image<std::uint64_t>& cl,
             const Image<std::uint64_t>& cr, int v, int lanes, PassBuffers& b, std::uint16_t* __restrict cost) {
  const int w = left.width(), nd = o.num_disparities, d_min = o.min_disparity_px;
  const auto cmax = static_cast<std::uint16_t>(o.maxCost());
  if (o.cost == MatchingCost::kCensus) {
    // The right row reversed, so that the right pixels u - d_min - k of one u are contiguous in k.
    const std::uint64_t* __restrict right_row = cr.row(v);
    std::uint64_t* __restrict rev = b.reversed.data();
    for (int i = 0; i < w; ++i) rev[i] = right_row[w - 1 - i];
    const std::uint64_t* left_row = cl.row(v);
    for (int u = 0; u < w; ++u) {
      std::uint16_t* __restrict c = cost + static_cast<std::size_t>(u) * lanes;
      const std::uint64_t code = left_row[u];
      const std::uint64_t* __restrict r = rev + (w - 1 - u + d_min);
      const int valid = std::clamp(u - d_min + 1, 0, nd);
      for (int k = 0; k < valid; ++k) c[k] = static_cast<std::uint16_t>(std::popcount(code ^ r[k]));
      for (int k = valid; k < nd; ++k) c[k] = cmax;
    }
  } else {
    // Birchfield-Tomasi, its half-pixel intervals computed once a row (detail::birchfieldTomasi's terms).
    const std::uint8_t* lrow = left.row(v);
    const std::uint8_t* rrow = right.row(v);
    for (int x = 0; x < w; ++x) {
      b.left_intervals[static_cast<std::size_t>(x)] = btInterval(lrow, x, w);
      b.right_intervals[static_cast<std::size_t>(x)] = btInterval(rrow, x, w);
    }
    for (int u = 0; u < w; ++u) {
      std::uint16_t* __restrict c = cost + static_cast<std::size_t>(u) * lanes;
      const int il = 2 * lrow[u];
      const BtInterval left = b.left_intervals[static_cast<std::size_t>(u)];
      const int valid = std::clamp(u - d_min + 1, 0, nd);
      for (int k = 0; k < valid; ++k) {
        const int j = u - d_min - k;
        c[k] = static_cast<std::uint16_t>(btCost(il, left, 2 * rrow[j], b.right_intervals[static_cast<std::size_t>(j)]));
      }
      for (int k = valid; k < nd; ++k) c[k] = cmax;
    }
  }
  for (int u = 0; u < w; ++u) std::fill(cost + static_cast<std::size_t>(u) * lanes + nd, cost + (u + 1) * lanes, 0);
}

namespace {

/// The portable kernel's step of one path at one pixel (eq. 13): `prev` points to lane 0 of the
/// previous pixel's L, with kSgmGuard at prev[-1] and prev[nd]. Returns min_k L.
inline std::uint16_t pathStep(const std::uint16_t* __restrict c, const std::uint16_t* __restrict prev,
                              std::uint16_t prev_min, int p1, int p2, int nd, std::uint16_t* __restrict out,
                              std::uint16_t* __restrict sum) {
  const auto jump = static_cast<std::uint16_t>(prev_min + p2);
  const auto step = static_cast<std::uint16_t>(p1);
  std::uint16_t lowest = std::numeric_limits<std::uint16_t>::max();
  for (int k = 0; k < nd; ++k) {
    const std::uint16_t a = std::min(prev[k], jump);
    const std::uint16_t b = std::min(static_cast<std::uint16_t>(prev[k - 1] + step),
                                     static_cast<std::uint16_t>(prev[k + 1] + step));
    const auto l = static_cast<std::uint16_t>(c[k] + std::min(a, b) - prev_min);
    out[k] = l;
    sum[k] = static_cast<std::uint16_t>(sum[k] + l);
    lowest = std::min(lowest, l);
  }
  return lowest;
}

}  // namespace

void PassBuffers::resize(int w, int lanes, int vertical_paths, int guard) {
  const auto W = static_cast<std::size_t>(w), L = static_cast<std::size_t>(lanes), G = static_cast<std::size_t>(guard);
  const std::size_t slot = L + 2 * G;  // one pixel's lanes with a guard block each side
  if (cost.size() != 2 * W * L || slot_lanes != slot || guard_lanes != G ||
      rows.size() != static_cast<std::size_t>(2 * vertical_paths) * W * slot) {
    slot_lanes = slot;
    guard_lanes = G;
    cost.assign(2 * W * L, 0);
    reversed.assign(W, 0);
    left_intervals.assign(W, {});
    right_intervals.assign(W, {});
    sums.assign(2 * W * L, 0);
    rows.assign(static_cast<std::size_t>(2 * vertical_paths) * W * slot, kSgmGuard);
    row_min.assign(static_cast<std::size_t>(2 * vertical_paths) * W, 0);
    horizontal.assign(2 * slot, kSgmGuard);
    start.assign(slot, kSgmGuard);
    std::fill_n(start.begin() + static_cast<std::ptrdiff_t>(G), L, 0);
  }
}

void aggregatePassPortable(const PassInput& in, bool forward, PassBuffers& b, const RowSink& sink) {
  const SgmMatcherOptions& o = *in.options;
  const int w = in.left->width(), h = in.left->height(), nd = o.num_disparities, lanes = in.lanes;
  const int vertical_paths = o.paths == 8 ? 3 : 1;
  b.resize(w, lanes, vertical_paths, 1);
  const std::size_t slot = b.slot_lanes;
  constexpr int kGuard = 1;
  const int s = forward ? 1 : -1;
  const auto row_slot = [&](int path, int parity, int u) {
    return b.rows.data() + ((static_cast<std::size_t>(path) * 2 + parity) * w + u) * slot + kGuard;
  };
  const auto row_min = [&](int path, int parity, int u) -> std::uint16_t& {
    return b.row_min[(static_cast<std::size_t>(path) * 2 + parity) * w + u];
  };
  const std::uint16_t* start = b.start.data() + kGuard;
  for (int i = 0, v = forward ? 0 : h - 1; i < h; ++i, v += s) {
    costRow(o, *in.left, *in.right, *in.census_left, *in.census_right, v, lanes, b, b.cost.data());
    std::uint16_t* sums = sink.target(v, b);
    if (const std::uint16_t* initial = sink.initial ? sink.initial(v) : nullptr) {
      std::copy_n(initial, static_cast<std::size_t>(w) * lanes, sums);
    } else {
      std::fill_n(sums, static_cast<std::size_t>(w) * lanes, 0);
    }
    const std::uint8_t* img = in.left->row(v);
    const std::uint8_t* img_prev = i > 0 ? in.left->row(v - s) : nullptr;
    const int cur = i & 1, prev = cur ^ 1;
    std::uint16_t h_min = 0;
    for (int j = 0, u = forward ? 0 : w - 1; j < w; ++j, u += s) {
      const std::uint16_t* c = b.cost.data() + static_cast<std::size_t>(u) * lanes;
      std::uint16_t* sum = sums + static_cast<std::size_t>(u) * lanes;
      // The path along the row, from u - s.
      std::uint16_t* h_out = b.horizontal.data() + (j & 1) * slot + kGuard;
      const std::uint16_t* h_prev = j > 0 ? b.horizontal.data() + ((j & 1) ^ 1) * slot + kGuard : start;
      const int h_p2 = j > 0 ? adaptedP2(o, std::abs(img[u] - img[u - s])) : o.p2;
      h_min = pathStep(c, h_prev, j > 0 ? h_min : 0, o.p1, h_p2, nd, h_out, sum);
      // The paths from the previous row: straight (column u), and the diagonals (u - 1, u + 1).
      for (int path = 0; path < vertical_paths; ++path) {
        const int pu = path == 0 ? u : path == 1 ? u - 1 : u + 1;
        const bool inside = img_prev != nullptr && pu >= 0 && pu < w;
        const std::uint16_t* p = inside ? row_slot(path, prev, pu) : start;
        const std::uint16_t p_min = inside ? row_min(path, prev, pu) : 0;
        const int p2 = inside ? adaptedP2(o, std::abs(img[u] - img_prev[pu])) : o.p2;
        row_min(path, cur, u) = pathStep(c, p, p_min, o.p1, p2, nd, row_slot(path, cur, u), sum);
      }
    }
    sink.done(v, sums);
  }
}

void winnersRowPortable(const SgmMatcherOptions& o, int w, int lanes, const std::uint16_t* sums, WinnerBuffers& b,
                        std::int16_t* out_int, float* out) {
  const int nd = o.num_disparities, d_min = o.min_disparity_px;
  const bool lr = o.lr_max_diff_px >= 0;
  if (lr) {
    // The right view's winners, indexed by w - 1 - j (j = u - d_min - k the right column), so that one
    // u's candidates are contiguous; u ascending visits each j's k ascending: ties keep the smaller.
    b.right_cost.assign(static_cast<std::size_t>(w), std::numeric_limits<std::uint16_t>::max());
    b.right_k.assign(static_cast<std::size_t>(w), 0);
    for (int u = d_min; u < w; ++u) {
      const std::uint16_t* __restrict s = sums + static_cast<std::size_t>(u) * lanes;
      std::uint16_t* __restrict rc = b.right_cost.data() + (w - 1 - u + d_min);
      std::int16_t* __restrict rk = b.right_k.data() + (w - 1 - u + d_min);
      const int valid = std::min(u - d_min + 1, nd);
      for (int k = 0; k < valid; ++k) {
        const bool better = s[k] < rc[k];
        rc[k] = better ? s[k] : rc[k];
        rk[k] = better ? static_cast<std::int16_t>(k) : rk[k];
      }
    }
  }
  for (int u = 0; u < w; ++u) {
    const std::uint16_t* s = sums + static_cast<std::size_t>(u) * lanes;
    const auto sum = [s](int k) { return static_cast<long>(s[k]); };
    const int k_max = std::min(nd - 1, u - d_min);
    if (k_max < 0) {
      storeSgmPixel(o, k_max, 0, sum, -1, -1, out_int[u], out[u]);
      continue;
    }
    int k_best = 0;
    std::uint16_t best = s[0];
    for (int k = 1; k <= k_max; ++k)
      if (s[k] < best) best = s[k], k_best = k;
    int second = -1;
    if (o.uniqueness_ratio_pct > 0) {
      std::uint16_t m = std::numeric_limits<std::uint16_t>::max();
      bool any = false;
      for (int k = 0; k <= k_max; ++k)
        if (k < k_best - 1 || k > k_best + 1) m = std::min(m, s[k]), any = true;
      second = any ? m : -1;
    }
    const int rk = lr ? b.right_k[static_cast<std::size_t>(w - 1 - (u - d_min - k_best))] : -1;
    storeSgmPixel(o, k_max, k_best, sum, second, rk, out_int[u], out[u]);
  }
}

struct SgmWorkspace {
  Image<std::uint64_t> census_left, census_right;
  template <typename T>
  using Volume = std::vector<T, HugePageAllocator<T>>;
  Volume<std::uint16_t> forward_sums, backward_sums;  ///< [v][u][k]; backward only with threads
  Volume<std::uint8_t> forward_sums_narrow;           ///< the forward sums in 8 bits, where they fit
  std::vector<std::uint16_t> forward_row;                  ///< one row of them widened again
  PassBuffers pass[2];
  /// The 8-bit kernel's sums [v][u][k]; backward only with threads. The volumes are in huge pages:
  /// a first call touches w h D bytes each, which in 4 kB pages costs more than the matching itself.
  Volume<std::uint8_t> forward_u8, backward_u8;
  std::vector<std::uint8_t> backward_rows_u8;         ///< the 8-bit kernel's rows in flight, single-threaded
  CensusPlanes census_planes_left, census_planes_right;  ///< the 8-bit kernel's census
  PassBuffersU8 pass_u8[2];
  std::vector<WinnerBuffers> winners;
  std::vector<std::int16_t> disp_int;
  cv::Mat speckle_buffer;
};

}  // namespace detail

SgmMatcher::SgmMatcher(SgmMatcherOptions options)
    : options_(options), workspace_(std::make_unique<detail::SgmWorkspace>()) {
  options_.validate();
}
SgmMatcher::~SgmMatcher() = default;
SgmMatcher::SgmMatcher(SgmMatcher&&) noexcept = default;
SgmMatcher& SgmMatcher::operator=(SgmMatcher&&) noexcept = default;

DisparityImage SgmMatcher::compute(const ImageU8& left, const ImageU8& right, MatchTimings* timings) {
  DisparityImage disparity;
  compute(left, right, disparity, timings);
  return disparity;
}

std::size_t SgmMatcher::workspaceBytes() const {
  const detail::SgmWorkspace& ws = *workspace_;
  std::size_t bytes = (ws.census_left.size() + ws.census_right.size()) * sizeof(std::uint64_t) +
                      (ws.forward_sums.capacity() + ws.backward_sums.capacity() + ws.forward_row.capacity()) *
                          sizeof(std::uint16_t) +
                      ws.forward_sums_narrow.capacity() +
                      ws.disp_int.capacity() * sizeof(std::int16_t);
  bytes += ws.forward_u8.capacity() + ws.backward_u8.capacity() + ws.backward_rows_u8.capacity() +
           ws.census_planes_left.data.capacity() + ws.census_planes_right.data.capacity() +
           ws.census_planes_left.padded.capacity() + ws.census_planes_right.padded.capacity();
  for (const auto& p : ws.pass) bytes += p.bytes();
  for (const auto& p : ws.pass_u8) bytes += p.bytes();
  for (const auto& b : ws.winners) bytes += (b.right_cost.capacity() + b.right_k.capacity()) * 2 + b.row.bytes();
  return bytes;
}

void SgmMatcher::aggregateU8(const ImageU8& left, DisparityImage& disparity) {
  using namespace detail;
  const SgmMatcherOptions& o = options_;
  SgmWorkspace& ws = *workspace_;
  const int w = left.width(), h = left.height();
  const PassInputU8 in{&o, &left, &ws.census_planes_left, &ws.census_planes_right,
                       roundUp(o.num_disparities, kSgmU8Lanes)};
  const std::size_t row_len = static_cast<std::size_t>(w) * static_cast<std::size_t>(in.lanes);
  const auto volume_row = [row_len](auto& volume, int v) {
    return volume.data() + static_cast<std::size_t>(v) * row_len;
  };
  const int threads = bandThreads(o.threads, h);
  ws.winners.resize(static_cast<std::size_t>(threads));
  const auto winners = [&](int v, const std::uint8_t* backward, int t) {
    winnersRowAvx512U8(o, w, in.lanes, volume_row(ws.forward_u8, v), backward, ws.winners[static_cast<std::size_t>(t)],
                       ws.disp_int.data() + static_cast<std::size_t>(v) * w, disparity.row(v));
  };
  ws.forward_u8.resize(row_len * static_cast<std::size_t>(h));
  const RowSinkU8 into_forward{[&](int v) { return volume_row(ws.forward_u8, v); }, {}};
  if (threads == 1) {
    ws.backward_u8 = {};
    ws.backward_rows_u8.resize(kSgmU8Rows * row_len);  // the pass's rows in flight
    aggregatePassAvx512U8(in, true, ws.pass_u8[0], into_forward);
    const RowSinkU8 finish{[&](int v) { return ws.backward_rows_u8.data() + static_cast<std::size_t>(v % kSgmU8Rows) * row_len; },
                           [&](int v, const std::uint8_t* backward) { winners(v, backward, 0); }};
    aggregatePassAvx512U8(in, false, ws.pass_u8[1], finish);
    return;
  }
  // The two passes at once, each into its own volume; then the winners in bands of rows.
  ws.backward_rows_u8 = {};
  ws.backward_u8.resize(row_len * static_cast<std::size_t>(h));
  const RowSinkU8 into_backward{[&](int v) { return volume_row(ws.backward_u8, v); }, {}};
  {
    std::jthread forward([&] { aggregatePassAvx512U8(in, true, ws.pass_u8[0], into_forward); });
    aggregatePassAvx512U8(in, false, ws.pass_u8[1], into_backward);
  }
  const auto band = [&](int t) {
    for (int v = h * t / threads; v < h * (t + 1) / threads; ++v) winners(v, volume_row(ws.backward_u8, v), t);
  };
  std::vector<std::jthread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(band, t);
  band(0);
}

void SgmMatcher::compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity,
                         MatchTimings* timings) {
  using namespace detail;
  requireStereoPair(left, right);
  const SgmMatcherOptions& o = options_;
  o.validateFor(left.width(), left.height());
  SgmWorkspace& ws = *workspace_;
  const int w = left.width(), h = left.height();
  const bool u8 = o.kernel == MatcherKernel::kAuto && sgmU8Usable(o);

  auto t0 = std::chrono::steady_clock::now();
  if (u8) {  // the kernel follows from the options alone: a matcher uses one
    censusPlanesU8(left, o.block_size, false, 0, ws.census_planes_left);
    censusPlanesU8(right, o.block_size, true, o.min_disparity_px + roundUp(o.num_disparities, kSgmU8Lanes),
                   ws.census_planes_right);
  } else if (o.cost == MatchingCost::kCensus) {
    censusTransform(left, o.block_size, ws.census_left);
    censusTransform(right, o.block_size, ws.census_right);
  }
  if (timings) timings->prefilter_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  ws.disp_int.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  if (!sameSize(disparity, left)) disparity = DisparityImage(w, h);
  if (u8) {
    aggregateU8(left, disparity);
  } else {
    aggregateWide(left, right, disparity);
  }
  if (timings) timings->matching_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  if (o.speckle_window_px > 0) {
    removeSpeckles(ws.disp_int, w, h, o.speckle_window_px, o.speckle_range_px, ws.speckle_buffer, disparity);
  }
  if (timings) timings->speckle_ms = msSince(t0);
}

void SgmMatcher::aggregateWide(const ImageU8& left, const ImageU8& right, DisparityImage& disparity) {
  using namespace detail;
  const SgmMatcherOptions& o = options_;
  SgmWorkspace& ws = *workspace_;
  const int w = left.width(), h = left.height();
  const bool avx512 = o.kernel == MatcherKernel::kAuto && sgmAvx512Usable(o);
  PassInput in{&o, &left, &right, &ws.census_left, &ws.census_right,
               avx512 ? roundUp(o.num_disparities, kSgmAvx512Lanes) : o.num_disparities};
  const auto pass = avx512 ? &aggregatePassAvx512 : &aggregatePassPortable;
  const auto winners_row = avx512 ? &winnersRowAvx512 : &winnersRowPortable;
  const auto lanes = static_cast<std::size_t>(in.lanes);
  const std::size_t row_len = static_cast<std::size_t>(w) * lanes;
  const int threads = bandThreads(o.threads, h);
  ws.winners.resize(static_cast<std::size_t>(threads));
  const auto winners = [&](int v, const std::uint16_t* sums, WinnerBuffers& b) {
    winners_row(o, w, in.lanes, sums, b, ws.disp_int.data() + static_cast<std::size_t>(v) * w, disparity.row(v));
  };
  const auto forward_row = [&](int v) { return ws.forward_sums.data() + static_cast<std::size_t>(v) * row_len; };
  RowSink into_forward{[&](int v, PassBuffers&) { return forward_row(v); }, nullptr, [](int, const std::uint16_t*) {}};
  // The forward pass's sum of paths/2 paths is at most paths/2 (Cmax + P2): in 8 bits when that fits
  // (the defaults: 2 (24 + 86) = 220), which halves the memory the image's sums take, and its traffic.
  const bool narrow = threads == 1 && o.paths / 2 * (o.maxCost() + o.p2) <= 255;
  if (threads == 1) {
    ws.backward_sums = {};
    if (narrow) {
      ws.forward_sums = {};
      ws.forward_sums_narrow.resize(row_len * static_cast<std::size_t>(h));
      ws.forward_row.resize(2 * row_len);
      into_forward.target = [](int v, PassBuffers& b) { return b.sums.data() + (v & 1) * (b.sums.size() / 2); };
      into_forward.done = [&](int v, const std::uint16_t* sums) {
        narrowRow(sums, ws.forward_sums_narrow.data() + static_cast<std::size_t>(v) * row_len, row_len);
      };
    } else {
      ws.forward_sums_narrow = {};
      ws.forward_sums.resize(row_len * static_cast<std::size_t>(h));
    }
    pass(in, true, ws.pass[0], into_forward);
    // Backward: a row buffer that starts from the forward sums of the row, then the winners.
    const auto forward_initial = [&](int v) -> const std::uint16_t* {
      if (!narrow) return forward_row(v);
      std::uint16_t* dst = ws.forward_row.data() + (v & 1) * row_len;
      widenRow(ws.forward_sums_narrow.data() + static_cast<std::size_t>(v) * row_len, dst, row_len);
      return dst;
    };
    RowSink finish{[](int v, PassBuffers& b) { return b.sums.data() + (v & 1) * (b.sums.size() / 2); }, forward_initial,
                   [&](int v, const std::uint16_t* sums) { winners(v, sums, ws.winners[0]); }};
    pass(in, false, ws.pass[1], finish);
  } else {
    // The two passes at once, each into its own volume; then the winners in bands of rows.
    ws.forward_sums_narrow = {};
    ws.forward_sums.resize(row_len * static_cast<std::size_t>(h));
    ws.backward_sums.resize(row_len * static_cast<std::size_t>(h));
    RowSink into_backward{
        [&](int v, PassBuffers&) { return ws.backward_sums.data() + static_cast<std::size_t>(v) * row_len; }, nullptr,
        [](int, const std::uint16_t*) {}};
    {
      std::jthread forward([&] { pass(in, true, ws.pass[0], into_forward); });
      pass(in, false, ws.pass[1], into_backward);
    }
    const auto band = [&](int t) {
      for (int v = h * t / threads; v < h * (t + 1) / threads; ++v) {
        std::uint16_t* __restrict s = ws.forward_sums.data() + static_cast<std::size_t>(v) * row_len;
        const std::uint16_t* __restrict b = ws.backward_sums.data() + static_cast<std::size_t>(v) * row_len;
        for (std::size_t i = 0; i < row_len; ++i) s[i] = static_cast<std::uint16_t>(s[i] + b[i]);
        winners(v, s, ws.winners[static_cast<std::size_t>(t)]);
      }
    };
    std::vector<std::jthread> workers;
    for (int t = 1; t < threads; ++t) workers.emplace_back(band, t);
    band(0);
  }
}

}  // namespace stereonav::stereo
