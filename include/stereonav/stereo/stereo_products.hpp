#pragma once
// A rectified pair through the chosen matcher (SAD, eq. 9, or SGM) and, with a geometry, reprojection (eq. 10-11).
#include <optional>

#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/core/stereo_products.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::stereo {

/// Matches (and, with a geometry, reprojects, coloured by `left_colour`). Throws Error on bad input.
/// With `warm_up`, the matcher first runs once untimed, so the timings are those of a robot's steady
/// state (buffers allocated) rather than of a first frame.
StereoProducts runStereo(const ImageU8& left, const ImageU8& right, const ImageRgb8& left_colour,
                         const MatcherOptions& options, const std::optional<RectifiedGeometry>& geometry,
                         bool warm_up = false);

/// The share of the matched pixels whose disparity lies in the range's last two values. A surface
/// nearer than the range allows has its costs falling towards the range's end, so its winners pile
/// up there: a large share says the range is too small for the scene.
double rangeEndShare(const DisparityImage& disparity, int min_disparity_px, int num_disparities);

}  // namespace stereonav::stereo
