#pragma once
// Beyond the paper (issue 19 §1): which heights above each cell a frame saw free. The column over a
// cell, from the ground to the robot's height (ObstacleOptions::overhang_limit_m), is cut into bands
// of kClearanceBandM; band 0 holds the ground and what the robot climbs. A band is seen free when the
// camera ray through its centre ends beyond it: the pixel it projects to matched something farther
// away (a hole in the disparity takes the range of the nearest match below it in its image column,
// the free-space rule of the hidden-obstacle inference: a plain wall stands where the floor ends). A
// cell is free for the body only when every band above band 0 has been seen free: floor seen under a
// table top lower than the body does not make the cell passable, however much of it there is.
#include <cstdint>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/mapping/local_grid.hpp"
#include "stereonav/mapping/terrain_map.hpp"

namespace stereonav::mapping {

inline constexpr double kClearanceBandM = 0.05;
inline constexpr int kMaxClearanceBands = 16;

/// The bands a cell's column must have been seen free in for the body to stand there: bits 1 .. n-1,
/// n = ceil(overhang_limit_m / kClearanceBandM) (at most kMaxClearanceBands).
std::uint16_t bodyBands(const ObstacleOptions& options);

/// The height up to which a cell's column is known free: the top of the last band of the unbroken run
/// from band 1 up that `free_bands` holds (0 when band 1 was never seen free) [m].
double freeClearanceM(std::uint16_t free_bands);

/// Samples the bands of `bodyBands(options)` above every cell of `map` (ground: the cell's, or 0 where
/// it has none) in `disparity`, and writes each cell's free bands to `map.free_bands`. `scratch` keeps
/// the hole-filled disparity between calls.
void observeClearance(const DisparityImage& disparity, const RectifiedGeometry& geometry, const FrameTransform& frame,
                      const ObstacleOptions& options, double disparity_sigma_px, TerrainMap& map,
                      std::vector<float>& scratch);

}  // namespace stereonav::mapping
