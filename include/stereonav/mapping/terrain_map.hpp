#pragma once
// §III.C and §IV.A: the local grid turned into Obstacle / Passable / Unknown cells, in the paper's
// five steps:
//  1. scan the cells along X (near to far) and row by row;
//  2. Obstacle_flag from obstacle evaluation: a slope (eq. 13) or a step from the last drivable
//     cell, or points between the climbable step and the overhang limit above the cell's ground
//     (an obstacle standing there, or an overhang lower than the robot);
//  3. the m x m robot-size mask around every obstacle cell clears Passable_flag (the paper: 30 cm robot
//     on 10 cm cells, 3 x 3; stereonav's default is 5 x 5, see ObstacleOptions::mask_cells);
//  4. Passable_flag = last AND new, so a cleared flag stays cleared;
//  5. cells with too few points (edges, occlusions, beyond range) are Unknown.
// Beyond the paper: the step and slope thresholds widen with range by the stereo height error
// (LocalGrid's StereoNoise), so far noise is not taken for obstacles; a low sill stays passable
// because eq. 13's slope is measured over two cells as well as one.
#include <cstdint>
#include <string_view>
#include <vector>

#include "stereonav/mapping/local_grid.hpp"

namespace stereonav::mapping {

enum class CellClass : std::uint8_t {
  kUnknown = 0,
  kPassable = 1,
  kObstacle = 2,  ///< Obstacle_flag set
  kBlocked = 3,   ///< no obstacle here, but within the robot-size mask of one (Passable_flag cleared)
  /// Beyond the paper: ground seen free, but the cell just behind it, seen from the camera, is
  /// Unknown (an occlusion, or a surface the matcher could not match: a plain wall's foot, a box side
  /// seen edge-on). The body centred here would reach into unseen space, so it is not Passable.
  kFrontier = 4,
};

/// kHidden: no points, but the floor seen up to it is hidden behind it (OcclusionOptions). kNear: no
/// points, and no floor at all below the hole: something nearer than the nearest ground in view
/// hides it (LocalGrid::nearOccluders); it stands between the robot and this cell.
enum class ObstacleCause : std::uint8_t { kNone = 0, kSlope, kStep, kOverhang, kObstacle, kHidden, kNear };
/// An obstacle inferred from a hole in the disparity (kHidden, kNear): placed no better than a cell or two.
inline bool inferred(ObstacleCause c) { return c == ObstacleCause::kHidden || c == ObstacleCause::kNear; }
std::string_view toString(CellClass c);
std::string_view toString(ObstacleCause c);

struct ObstacleOptions {
  double slope_limit_deg = 15.0;  ///< eq. 13's threshold: steeper ground is an obstacle
  /// The paper's "high limit": things up to this height above the ground (sills) are climbed; at
  /// most the robot's ground clearance.
  double step_limit_m = 0.03;
  /// The paper's "low limit": hanging things higher than this pass over the robot; at least the
  /// robot's height.
  double overhang_limit_m = 0.50;
  double overhang_gap_m = 0.10;  ///< free space under an obstacle that makes it an overhang (for reports)
  int min_points = 6;            ///< a cell with fewer points is Unknown ...
  /// ... and, from stereo, one with fewer than this share of the pixels a floor cell at its range
  /// covers (about f^2 c^2 H / r^3), so that a few stray matches on a plain wall cannot pass for seen
  /// floor. Off by default: at 0.15 it did not stop the painted-wall collision it was meant for and
  /// lowered bench-nav's success from 88 % to 82 % (docs/mapping.md).
  double min_coverage = 0.0;
  int obstacle_min_points = 4;   ///< points in the obstacle band needed for Obstacle_flag ...
  double obstacle_min_fraction = 0.04;  ///< ... and as a share of the cell's points
  double ground_min_fraction = 0.02;    ///< the ground is the lowest height bin with this share
  double noise_k_sigma = 3.0;    ///< thresholds widen by this many height sigmas (0 = the paper's fixed ones)
  /// Beyond the paper: the step test also across the rows, between cells side by side (a ramp's side
  /// edge, which no row of eq. 13's scan crosses).
  bool steps_across_rows = true;
  /// m of the m x m mask, odd. The paper's 3 x 3 for a 30 cm robot on 10 cm cells leaves 10 cm between
  /// an obstacle cell and the centre's cell, while the body reaches 15 cm (21 cm at its corners) from
  /// a centre that may sit anywhere in its cell: in the simulator the robot grazed a box's corner with
  /// 3 x 3. The default 5 x 5 keeps the centre 20-25 cm from any obstacle cell.
  int mask_cells = 5;
  /// A cell where this many image columns saw the floor end under a hole in the disparity is an
  /// obstacle (LocalGrid::occluders; 0 = never).
  int occluder_min_columns = 3;
  bool frontiers = true;         ///< mark kFrontier cells (beyond the paper) ...
  int frontier_cells = 7;        ///< ... within this square of an unknown cell, odd
  void validate() const;
};

/// One frame's classified cells (or a window of the world grid), robot level frame.
struct TerrainMap {
  GridGeometry geometry;
  std::vector<CellClass> cls;
  std::vector<ObstacleCause> cause;  ///< why a cell is an obstacle (kNone otherwise)
  std::vector<float> ground_m;       ///< estimated ground height; NaN where unknown
  std::vector<float> top_m;          ///< highest obstacle point above the ground (obstacle cells)
  std::vector<float> low_m;          ///< lowest point of the obstacle band above the ground (0 where none)
  std::vector<int> blocked_by;       ///< kBlocked cells: the obstacle cell whose mask cleared them
  /// The height bands above each cell seen free (clearance.hpp); all set until observeClearance()
  /// looks (a map of points without rays, as the paper's, knows nothing of them and assumes them free).
  std::vector<std::uint16_t> free_bands;
  void reset(const GridGeometry& g);
  CellClass at(int i, int j) const { return cls[geometry.index(i, j)]; }
  /// The cause that makes a cell impassable (its own, or that of the obstacle whose mask covers it).
  ObstacleCause impassableCause(int cell) const;
  int countOf(CellClass c) const;
};

/// Steps 1, 2 and 5: Obstacle_flag and Unknown per cell; every other cell with data is Passable.
void evaluateObstacles(const LocalGrid& grid, const ObstacleOptions& options, TerrainMap& out);
/// Steps 3 and 4: the m x m mask around every obstacle cell turns Passable and Unknown cells Blocked.
void applyRobotMask(int mask_cells, TerrainMap& map);

/// Beyond the paper: Passable cells with an Unknown neighbour (within `cells` x `cells`) farther from
/// `viewpoint_level_m` (the camera's ground position) and in front of it (along `view_direction`)
/// become kFrontier. Unknown cells nearer the camera (under and just in front of the robot, where it
/// cannot look) or behind it (never looked at, not hidden) do not count. Cells within `own_radius_m`
/// of the level frame's origin are never marked: the robot stands there.
void markFrontiers(int cells, const Eigen::Vector2d& viewpoint_level_m, const Eigen::Vector2d& view_direction,
                   TerrainMap& map, double own_radius_m = 0.0);

/// The whole of §III.C / §IV.A for one frame (and the frontier step, with options.frontiers).
void buildTerrainMap(const LocalGrid& grid, const ObstacleOptions& options, TerrainMap& out);

}  // namespace stereonav::mapping
