#include "stereonav/stereo/stereo_products.hpp"

#include <chrono>
#include <cmath>

#include "stereonav/stereo/reprojection.hpp"

namespace stereonav::stereo {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StereoProducts runStereo(const ImageU8& left, const ImageU8& right, const ImageRgb8& left_colour,
                         const MatcherOptions& options, const std::optional<RectifiedGeometry>& geometry,
                         bool warm_up) {
  StereoProducts out;
  StereoMatcher matcher(options);
  if (warm_up) matcher.compute(left, right, out.disparity);
  MatchTimings t;
  matcher.compute(left, right, out.disparity, &t);
  const bool sad = options.kind == MatcherKind::kSad;
  out.timings.push_back({sad ? "prefilter" : "census transform", t.prefilter_ms});
  out.timings.push_back({sad ? "SAD matching + filters (eq. 9)" : "SGM costs, paths + winners", t.matching_ms});
  out.timings.push_back({"speckle removal", t.speckle_ms});
  if (geometry) {
    out.depth.emplace();
    out.points.emplace();
    const auto reproject = [&] {
      depthFromDisparity(out.disparity, *geometry, *out.depth);
      reprojectToPoints(out.disparity, *geometry, &left_colour, {}, *out.points);
    };
    if (warm_up) reproject();
    const auto t0 = std::chrono::steady_clock::now();
    reproject();
    out.timings.push_back({"depth + 3D points (eq. 10-11)", msSince(t0)});
  }
  return out;
}

double rangeEndShare(const DisparityImage& disparity, int min_disparity_px, int num_disparities) {
  const float end_from = static_cast<float>(min_disparity_px + num_disparities - 2);
  long long matched = 0, at_end = 0;
  for (const float d : disparity.pixels()) {
    if (!std::isfinite(d)) continue;
    ++matched;
    at_end += d >= end_from;
  }
  return matched ? static_cast<double>(at_end) / static_cast<double>(matched) : 0.0;
}

}  // namespace stereonav::stereo
