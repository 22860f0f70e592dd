#pragma once
// Beyond the paper: the local maps of successive cycles fused in world coordinates, so the robot
// remembers what left its view when it turns, and forgets obstacles that have gone. Per cell a
// log-odds of "obstacle": every frame that saw the cell adds a hit (Obstacle_flag) or a miss (ground
// seen, nothing on it); camera rays that pass through a remembered obstacle below its top clear it too
// (something now seen behind it must have been seen through it). World frame, cells of cell_m.
// Beyond that (issue 19 §1), per cell the height bands above it that frames saw free (clearance.hpp):
// a cell is Passable only when its log-odds says free *and* every band of the body was seen free; a
// cell with floor seen but its body band never seen (under a table top, or only ever in frames that
// did not look that high) is Unknown.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/terrain_map.hpp"

namespace stereonav::mapping {

/// A cell's floor "seen free" in several frames: its log-odds at most this (four misses of the
/// default -0.4). Where such floor holds an obstacle now, something came there (a person walking).
inline constexpr float kSeenFreeLogOdds = -1.5f;

struct WorldGridOptions {
  double cell_m = 0.1;
  double x_min_m = -10, y_min_m = -10, x_max_m = 10, y_max_m = 10;  ///< the area remembered
  float hit = 0.85f;    ///< log-odds added where a frame saw an obstacle
  float miss = -0.4f;   ///< ... and where it saw free ground
  float clamp = 3.5f;   ///< |log-odds| bound, so a changed world is relearnt in a few frames
  float obstacle_threshold = 0.5f;  ///< above: Obstacle
  float free_threshold = -0.3f;     ///< below: Passable; between: Unknown
  bool clear_along_rays = true;
  /// The bands (clearance.hpp, bodyBands) a Passable cell must have been seen free in; 0: none (the
  /// log-odds alone decides, as when the frames carry no band observations).
  std::uint16_t body_bands = 0;
  void validate() const;
};

class WorldGrid {
 public:
  explicit WorldGrid(const WorldGridOptions& options = {});

  /// Fuses one frame's evaluated cells (its own observations: obstacle cells and cells with ground;
  /// the robot mask is not fused, it is re-applied to every window). `robot` is the pose the frame
  /// was taken from, `camera_level_m` the camera in that pose's level frame.
  void integrate(const TerrainMap& local, const Pose2& robot, const Eigen::Vector3d& camera_level_m);

  /// The robot's own footprint is free: it stands there. Cells within `radius_m` of the pose that are
  /// not remembered as obstacles are made Passable, on ground at the robot's level (the camera never
  /// sees under the robot).
  void markFootprintFree(const Pose2& robot, double radius_m);

  /// The remembered cells around a pose, in that pose's level frame (Obstacle / Passable / Unknown;
  /// apply the robot mask before planning).
  void window(const Pose2& robot, const GridGeometry& geometry, TerrainMap& out) const;

  CellClass classAt(double x_m, double y_m) const;  ///< kUnknown outside the grid
  float logOddsAt(double x_m, double y_m) const;    ///< 0 (no evidence) outside the grid
  CellClass classOf(int i, int j) const { return classify(index(i, j)); }
  /// The bands above the cell seen free (clearance.hpp), and the height up to which it is so.
  std::uint16_t freeBands(int i, int j) const { return free_bands_[index(i, j)]; }
  double freeClearanceM(int i, int j) const;
  float logOdds(int i, int j) const { return log_odds_[index(i, j)]; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  const WorldGridOptions& options() const { return options_; }

 private:
  int index(int i, int j) const { return j * cols_ + i; }
  int cellAt(double x_m, double y_m) const;  ///< -1 outside
  /// The cells a world-frame box covers, inclusive, clamped to the grid (empty, i0 > i1 or j0 > j1,
  /// when the box lies outside it).
  struct CellRange {
    int i0, j0, i1, j1;
  };
  CellRange cellsUnder(const Eigen::AlignedBox2d& box) const;
  CellClass classify(int cell) const {  // inline: the planner reads every cell's class every pace
    const float l = log_odds_[cell];
    if (l > options_.obstacle_threshold) return CellClass::kObstacle;
    if (l < options_.free_threshold && (free_bands_[cell] & options_.body_bands) == options_.body_bands) {
      return CellClass::kPassable;
    }
    return CellClass::kUnknown;
  }
  /// Stamps the world cells this frame's obstacle cells overlap (seen_obstacle_ = frame_stamp_).
  void markSeenObstacles(const TerrainMap& local, const PlanarFrame& frame);

  WorldGridOptions options_;
  int cols_ = 0, rows_ = 0;
  std::vector<float> log_odds_;
  std::vector<float> top_m_;     ///< highest obstacle point seen in the cell, above its ground
  std::vector<float> low_m_;     ///< lowest point of its obstacle band seen since it last held none
  std::vector<float> ground_m_;  ///< last ground height seen (level frame of the robot that saw it)
  std::vector<ObstacleCause> cause_;
  std::vector<std::uint16_t> free_bands_;  ///< seen free since the cell last held an obstacle
  std::vector<std::uint32_t> seen_obstacle_;  ///< the frame that last saw an obstacle over the cell
  std::uint32_t frame_stamp_ = 0;
};

/// The window the robot plans on: the remembered cells around `robot` (WorldGrid::window, `geometry`
/// in the robot's level frame), the robot mask re-applied and, with options.frontiers, the frontiers
/// seen from this frame's camera (`level`), none within the body's own place (`body_radius_m` and
/// half a cell). `before_mask`, when given, edits the window before the mask grows its obstacles
/// (MovingTracker::stampInto adds what moves).
void plannableWindow(const WorldGrid& grid, const Pose2& robot, const GridGeometry& geometry, const FrameTransform& level,
                     const ObstacleOptions& options, double body_radius_m, TerrainMap& out,
                     const std::function<void(TerrainMap&)>& before_mask = {});

}  // namespace stereonav::mapping
