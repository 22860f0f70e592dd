#include "stereonav/perception/pair_sync.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::perception {
namespace {

/// The smaller eigenvalue of the patch's structure tensor (central differences), per pixel.
double cornerStrength(const ImageU8& image, int u, int v, int half) {
  double xx = 0, yy = 0, xy = 0;
  for (int y = v - half; y <= v + half; ++y) {
    const std::uint8_t* above = image.row(y - 1);
    const std::uint8_t* row = image.row(y);
    const std::uint8_t* below = image.row(y + 1);
    for (int x = u - half; x <= u + half; ++x) {
      const double gx = 0.5 * (row[x + 1] - row[x - 1]), gy = 0.5 * (below[x] - above[x]);
      xx += gx * gx, yy += gy * gy, xy += gx * gy;
    }
  }
  const double n = (2.0 * half + 1) * (2.0 * half + 1);
  xx /= n, yy /= n, xy /= n;
  return 0.5 * (xx + yy - std::sqrt((xx - yy) * (xx - yy) + 4 * xy * xy));
}

struct Best {
  double score = -1;
  int x = 0, y = 0;  ///< the window's centre in the image searched
};

/// The best normalised cross-correlation of `from`'s window centred at (u, v) in `in`, over the
/// centres in columns [c_lo, c_hi] and rows v +- rows (all inside `in`). Integer sums (n = window
/// pixels): cov = n sum(TR) - sum(T) sum(R), var = n sum(X^2) - sum(X)^2, the dot product taken with
/// T' = n T - sum(T) so that it runs over the columns in one loop.
Best search(const ImageU8& from, int u, int v, const ImageU8& in, int c_lo, int c_hi, int rows, int win) {
  Best best;
  const int half = win / 2, n = win * win, positions = c_hi - c_lo + 1, width = positions + win - 1, x_lo = c_lo - half;
  if (positions < 1) return best;
  thread_local std::vector<std::int32_t> t, dot, col_sum, col_sum2;
  t.resize(static_cast<std::size_t>(n));
  std::int64_t sum_t = 0, sum_t2 = 0;
  for (int ty = 0; ty < win; ++ty)
    for (int tx = 0; tx < win; ++tx) {
      const int g = from.row(v - half + ty)[u - half + tx];
      t[static_cast<std::size_t>(ty * win + tx)] = g, sum_t += g, sum_t2 += g * g;
    }
  const double var_t = static_cast<double>(n * sum_t2 - sum_t * sum_t);
  if (var_t <= 0) return best;
  for (auto& w : t) w = n * w - static_cast<std::int32_t>(sum_t);
  dot.resize(static_cast<std::size_t>(positions));
  col_sum.resize(static_cast<std::size_t>(width));
  col_sum2.resize(static_cast<std::size_t>(width));
  for (int dy = -rows; dy <= rows; ++dy) {
    std::fill(dot.begin(), dot.end(), 0);
    std::fill(col_sum.begin(), col_sum.end(), 0);
    std::fill(col_sum2.begin(), col_sum2.end(), 0);
    for (int ty = 0; ty < win; ++ty) {
      const std::uint8_t* r = in.row(v + dy - half + ty) + x_lo;
      for (int c = 0; c < width; ++c) col_sum[c] += r[c], col_sum2[c] += r[c] * r[c];
      for (int tx = 0; tx < win; ++tx) {
        const std::int32_t w = t[static_cast<std::size_t>(ty * win + tx)];
        const std::uint8_t* rr = r + tx;
        for (int p = 0; p < positions; ++p) dot[p] += w * rr[p];
      }
    }
    std::int64_t s = 0, s2 = 0;
    for (int c = 0; c < win; ++c) s += col_sum[c], s2 += col_sum2[c];
    for (int p = 0; p < positions; ++p) {
      if (p > 0) s += col_sum[p + win - 1] - col_sum[p - 1], s2 += col_sum2[p + win - 1] - col_sum2[p - 1];
      const double var_r = static_cast<double>(n * s2 - s * s);
      if (var_r <= 0) continue;
      const double score = dot[p] / std::sqrt(var_t * var_r);
      if (score > best.score) best = Best{score, c_lo + p, v + dy};
    }
  }
  return best;
}

/// Normalised cross-correlation of `a`'s window at (ua, va) with `b`'s at (ub, vb).
double ncc(const ImageU8& a, int ua, int va, const ImageU8& b, int ub, int vb, int half) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (int y = -half; y <= half; ++y) {
    const std::uint8_t* ra = a.row(va + y) + ua;
    const std::uint8_t* rb = b.row(vb + y) + ub;
    for (int x = -half; x <= half; ++x) {
      const double p = ra[x], q = rb[x];
      sa += p, sb += q, saa += p * p, sbb += q * q, sab += p * q;
    }
  }
  const double n = (2.0 * half + 1) * (2.0 * half + 1);
  const double var = (n * saa - sa * sa) * (n * sbb - sb * sb);
  return var > 0 ? (n * sab - sa * sb) / std::sqrt(var) : 1.0;
}

}  // namespace

void PairSyncOptions::validate() const {
  requireThat(grid_cols >= 1 && grid_cols <= 64, "pair_sync.grid_cols", grid_cols, "in [1, 64]");
  requireThat(grid_rows >= 1 && grid_rows <= 64, "pair_sync.grid_rows", grid_rows, "in [1, 64]");
  requireThat(window_px >= 3 && window_px <= 31 && window_px % 2 == 1, "pair_sync.window_px", window_px, "odd, in [3, 31]");
  requireThat(max_disparity_px >= 1 && max_disparity_px <= 1024, "pair_sync.max_disparity_px", max_disparity_px, "in [1, 1024]");
  requireThat(search_rows_px >= 1 && search_rows_px <= 32, "pair_sync.search_rows_px", search_rows_px, "in [1, 32]");
  requireThat(off_row_px >= 1 && off_row_px <= search_rows_px, "pair_sync.off_row_px", off_row_px, "in [1, search_rows_px]");
  requireThat(min_corner_strength >= 0 && std::isfinite(min_corner_strength), "pair_sync.min_corner_strength",
              min_corner_strength, ">= 0");
  requireThat(min_score > 0 && min_score < 1, "pair_sync.min_score", min_score, "in (0, 1)");
  requireThat(max_row_self_similarity > 0 && max_row_self_similarity <= 1, "pair_sync.max_row_self_similarity",
              max_row_self_similarity, "in (0, 1] (1 = every patch)");
  requireThat(max_off_share > 0 && max_off_share < 1, "pair_sync.max_off_share", max_off_share, "in (0, 1)");
  requireThat(min_matches >= 1, "pair_sync.min_matches", min_matches, ">= 1");
}

std::string PairSyncCheck::describe() const {
  return fmt::format("{} of {} patches matched, {} of them off their row ({:.0f} %){}", matched, patches, off_row,
                     100.0 * offShare(), out_of_sync ? ": out of sync" : "");
}

PairSyncCheck checkPairSync(const ImageU8& left, const ImageU8& right, const PairSyncOptions& o) {
  if (left.width() != right.width() || left.height() != right.height()) {
    throw Error(fmt::format("pair sync check: the left image is {}x{}, the right {}x{}; a pair's images have one size",
                            left.width(), left.height(), right.width(), right.height()));
  }
  PairSyncCheck check;
  const int half = o.window_px / 2, rows = o.search_rows_px;
  // Patches need their window, one pixel for the gradients, the rows searched, and some columns to
  // their left: a patch at the left edge has its match outside the right image.
  const int u_lo = half + 1 + std::min(o.max_disparity_px / 4, 32), u_hi = left.width() - half - 2;
  const int v_lo = half + 1 + rows, v_hi = left.height() - half - 2 - rows;
  if (u_hi <= u_lo || v_hi <= v_lo) return check;
  constexpr int kCandidates = 4;  // per cell and axis
  for (int gy = 0; gy < o.grid_rows; ++gy) {
    for (int gx = 0; gx < o.grid_cols; ++gx) {
      const int cu0 = u_lo + (u_hi - u_lo) * gx / o.grid_cols, cu1 = u_lo + (u_hi - u_lo) * (gx + 1) / o.grid_cols;
      const int cv0 = v_lo + (v_hi - v_lo) * gy / o.grid_rows, cv1 = v_lo + (v_hi - v_lo) * (gy + 1) / o.grid_rows;
      double best = -1;
      int bu = 0, bv = 0;
      for (int a = 0; a < kCandidates; ++a) {
        for (int b = 0; b < kCandidates; ++b) {
          const int u = cu0 + (cu1 - cu0) * (2 * a + 1) / (2 * kCandidates), v = cv0 + (cv1 - cv0) * (2 * b + 1) / (2 * kCandidates);
          const double s = cornerStrength(left, u, v, half);
          if (s > best) best = s, bu = u, bv = v;
        }
      }
      if (best < o.min_corner_strength) continue;
      // A patch that looks like itself off_row_px rows up or down (texture drawn out along the
      // columns) cannot tell its row: a look-alike of it on another row would pass for a shift.
      if (std::max(ncc(left, bu, bv, left, bu, bv - o.off_row_px, half), ncc(left, bu, bv, left, bu, bv + o.off_row_px, half)) >
          o.max_row_self_similarity) {
        continue;
      }
      ++check.patches;
      const Best there = search(left, bu, bv, right, std::max(half + 1, bu - o.max_disparity_px), bu, rows, o.window_px);
      if (!(there.score >= o.min_score)) continue;
      ++check.matched;
      check.off_row += std::abs(there.y - bv) >= o.off_row_px;
    }
  }
  check.out_of_sync = check.matched >= o.min_matches && check.offShare() > o.max_off_share;
  return check;
}

}  // namespace stereonav::perception
