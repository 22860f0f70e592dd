#include "stereonav/stereo/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::stereo {

double DisparityMetrics::badAt(double threshold_px) const {
  for (std::size_t i = 0; i < kThresholdsPx.size(); ++i)
    if (kThresholdsPx[i] == threshold_px) return bad_fraction[i];
  throw InternalError(fmt::format("no bad-pixel rate kept for threshold {} px", threshold_px));
}

DisparityMetrics evaluateDisparity(const DisparityImage& estimate, const DisparityImage& gt, const ImageU8* mask) {
  if (!sameSize(estimate, gt)) {
    throw Error(fmt::format("estimate is {}x{} but ground truth is {}x{}: they must have the same size",
                            estimate.width(), estimate.height(), gt.width(), gt.height()));
  }
  if (mask && !sameSize(*mask, gt)) {
    throw Error(fmt::format("mask is {}x{} but ground truth is {}x{}: they must have the same size", mask->width(),
                            mask->height(), gt.width(), gt.height()));
  }
  DisparityMetrics m;
  std::array<long long, 4> bad{};
  long long valid = 0;
  double abs_sum = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const float g = gt.data()[i];
    if (!std::isfinite(g) || (mask && mask->data()[i] == 0)) continue;
    ++m.evaluated_pixels;
    const float e = estimate.data()[i];
    if (!std::isfinite(e)) {
      for (auto& b : bad) ++b;
      continue;
    }
    ++valid;
    const double err = std::abs(static_cast<double>(e) - g);
    abs_sum += err;
    for (std::size_t t = 0; t < bad.size(); ++t)
      if (err > DisparityMetrics::kThresholdsPx[t]) ++bad[t];
  }
  if (m.evaluated_pixels > 0) {
    const auto n = static_cast<double>(m.evaluated_pixels);
    for (std::size_t t = 0; t < bad.size(); ++t) m.bad_fraction[t] = static_cast<double>(bad[t]) / n;
    m.density = static_cast<double>(valid) / n;
  }
  m.mean_abs_error_px = valid > 0 ? abs_sum / static_cast<double>(valid) : 0.0;
  return m;
}

ImageU8 visibleInRight(const DisparityImage& left_truth, float tolerance_px) {
  const int w = left_truth.width(), h = left_truth.height();
  ImageU8 visible(w, h, 0);
  std::vector<float> nearest(static_cast<std::size_t>(w));  // per right-image column: the largest disparity warped there
  for (int v = 0; v < h; ++v) {
    std::fill(nearest.begin(), nearest.end(), -std::numeric_limits<float>::infinity());
    const float* d = left_truth.row(v);
    for (int u = 0; u < w; ++u) {
      if (!std::isfinite(d[u])) continue;
      const float x = static_cast<float>(u) - d[u];
      for (const float c : {std::floor(x), std::ceil(x)}) {
        if (c < 0.0f || c >= static_cast<float>(w)) continue;
        float& n = nearest[static_cast<std::size_t>(c)];
        n = std::max(n, d[u]);
      }
    }
    for (int u = 0; u < w; ++u) {
      if (!std::isfinite(d[u])) continue;
      const float x = std::round(static_cast<float>(u) - d[u]);
      if (x < 0.0f || x >= static_cast<float>(w)) continue;
      if (d[u] >= nearest[static_cast<std::size_t>(x)] - tolerance_px) visible(u, v) = 255;
    }
  }
  return visible;
}

}  // namespace stereonav::stereo
