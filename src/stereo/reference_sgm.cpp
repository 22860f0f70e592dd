// The plain-loop reference of SgmMatcher: the whole cost volume, then each path's recursion
// (Hirschmüller's eq. 13) walked pixel by pixel along the path, in int arithmetic, then the winners.
#include <algorithm>
#include <limits>
#include <vector>

#include "sgm_detail.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::stereo {

DisparityImage referenceSgm(const ImageU8& left, const ImageU8& right, const SgmMatcherOptions& o) {
  STEREONAV_CHECK(sameSize(left, right), "reference SGM needs images of the same size");
  o.validateFor(left.width(), left.height());
  const int w = left.width(), h = left.height(), nd = o.num_disparities;
  const auto index = [&](int u, int v, int k) {
    return (static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)) * nd + k;
  };

  // C(u, v, k), d = d_min + k; Cmax where u - d < 0 (not a candidate).
  Image<std::uint64_t> census_l, census_r;
  if (o.cost == MatchingCost::kCensus) {
    censusTransform(left, o.block_size, census_l);
    censusTransform(right, o.block_size, census_r);
  }
  std::vector<int> cost(static_cast<std::size_t>(w) * h * nd);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int k = 0; k < nd; ++k) {
        const int j = u - o.min_disparity_px - k;
        int c = o.maxCost();
        if (j >= 0) {
          c = o.cost == MatchingCost::kCensus ? detail::censusCost(census_l(u, v), census_r(j, v))
                                              : detail::birchfieldTomasi(left.row(v), right.row(v), w, u, j);
        }
        cost[index(u, v, k)] = c;
      }

  // S = sum over the paths r of L_r.
  static constexpr int kDirections[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  std::vector<int> sum(cost.size(), 0), path(cost.size());
  for (int r = 0; r < o.paths; ++r) {
    const int du = kDirections[r][0], dv = kDirections[r][1];
    // Visit pixels so that p - r always comes before p: rows in the direction of dv, columns of du.
    const int v0 = dv >= 0 ? 0 : h - 1, v_step = dv >= 0 ? 1 : -1;
    const int u0 = du >= 0 ? 0 : w - 1, u_step = du >= 0 ? 1 : -1;
    for (int v = v0; v >= 0 && v < h; v += v_step)
      for (int u = u0; u >= 0 && u < w; u += u_step) {
        const int pu = u - du, pv = v - dv;
        if (pu < 0 || pu >= w || pv < 0 || pv >= h) {
          for (int k = 0; k < nd; ++k) path[index(u, v, k)] = cost[index(u, v, k)];
          continue;
        }
        int prev_min = std::numeric_limits<int>::max();
        for (int k = 0; k < nd; ++k) prev_min = std::min(prev_min, path[index(pu, pv, k)]);
        const int p2 = detail::adaptedP2(o, std::abs(left(u, v) - left(pu, pv)));
        for (int k = 0; k < nd; ++k) {
          int best = std::min(path[index(pu, pv, k)], prev_min + p2);
          if (k > 0) best = std::min(best, path[index(pu, pv, k - 1)] + o.p1);
          if (k + 1 < nd) best = std::min(best, path[index(pu, pv, k + 1)] + o.p1);
          path[index(u, v, k)] = cost[index(u, v, k)] + best - prev_min;
        }
      }
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += path[i];
  }

  DisparityImage out(w, h);
  for (int v = 0; v < h; ++v) {
    // The right view's winners: right pixel j matches left pixel j + d.
    std::vector<int> right_k(static_cast<std::size_t>(w), -1);
    for (int j = 0; j < w; ++j) {
      for (int k = 0; k < nd; ++k) {
        const int u = j + o.min_disparity_px + k;
        if (u >= w) break;
        if (right_k[j] < 0 || sum[index(u, v, k)] < sum[index(j + o.min_disparity_px + right_k[j], v, right_k[j])])
          right_k[j] = k;
      }
    }
    for (int u = 0; u < w; ++u) {
      const int k_max = std::min(nd - 1, u - o.min_disparity_px);
      int k_best = 0, second = -1;
      for (int k = 1; k <= k_max; ++k)
        if (sum[index(u, v, k)] < sum[index(u, v, k_best)]) k_best = k;
      for (int k = 0; k <= k_max; ++k)
        if (std::abs(k - k_best) > 1 && (second < 0 || sum[index(u, v, k)] < second)) second = sum[index(u, v, k)];
      const int j = u - o.min_disparity_px - k_best;
      const int rk = k_max >= 0 && o.lr_max_diff_px >= 0 ? right_k[static_cast<std::size_t>(j)] : -1;
      out(u, v) = detail::finishSgmPixel(o, k_max, k_best, [&](int k) { return sum[index(u, v, k)]; }, second, rk);
    }
  }
  return out;
}

}  // namespace stereonav::stereo
