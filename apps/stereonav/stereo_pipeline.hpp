#pragma once
// What `stereonav stereo` and `stereonav demo` share: the matcher's flags, and a rectified pair turned
// into disparity, depth and points, written as PFM / PNG / PLY.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stereonav/core/image.hpp"
#include "stereonav/core/point_cloud.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::app {

/// Adds --min-disp --num-disp --block --threads --prefilter ... bound to `options`.
void addMatcherFlags(CLI::App& cmd, stereo::SadMatcherOptions& options);

struct StageTime {
  std::string stage;
  double ms;
};

struct StereoProducts {
  DisparityImage disparity;
  std::optional<DepthImage> depth;        ///< with a geometry
  std::optional<CameraPointCloud> points; ///< with a geometry
  std::vector<StageTime> timings;
};

/// Matches (and, with a geometry, reprojects, eq. 10-11). Throws Error on bad input. With
/// `warm_up`, the matcher first runs once untimed, so the timings are those of a robot's steady
/// state (buffers allocated) rather than of a first frame.
StereoProducts runStereo(const ImageU8& left, const ImageU8& right, const ImageRgb8& left_colour,
                         const stereo::SadMatcherOptions& options, const std::optional<RectifiedGeometry>& geometry,
                         bool warm_up = false);

/// Writes disparity.pfm / disparity.png (+ depth.pfm, depth.png, points.ply); returns the file names.
std::vector<std::string> writeStereoProducts(const std::filesystem::path& dir, const StereoProducts& products,
                                             int num_disparities);

void printTimings(const std::vector<StageTime>& timings);

}  // namespace stereonav::app
