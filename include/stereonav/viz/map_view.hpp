#pragma once
// Pictures of maps for people, in the paper's colours (Fig. 5-6): green passable, red impassable
// (darker with a black dot: the obstacle cells themselves; lighter: cleared by the robot-size mask),
// yellow unknown; the arcs red when infeasible, green when feasible, white the chosen one.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "stereonav/planning/arc_planner.hpp"

namespace stereonav::viz {

struct LocalMapPicture {
  const planning::ArcPlanner* planner = nullptr;  ///< arcs drawn when given, with `plan`
  const planning::Plan* plan = nullptr;
  std::optional<Eigen::Vector2d> goal_level_m;     ///< drawn inside the window, else as an arrow at its edge
  int px_per_cell = 16;
};

/// The robot at the bottom, looking up the image (forward = up, left = left), a legend below. BGR.
cv::Mat drawLocalMap(const mapping::TerrainMap& map, const LocalMapPicture& what = {});

/// The world grid's cells over `base` (a top view of the world, or blank when empty), world frame,
/// north up; `to_pixel` maps world metres to base pixels. Unknown cells leave the base visible.
struct WorldPicture {
  cv::Mat base;  ///< BGR; when empty, a grey canvas sized to the grid
  double px_per_m = 50.0;
  double x0_m = 0, y0_m = 0;  ///< world point at the picture's lower left corner
};
WorldPicture drawWorldGrid(const mapping::WorldGrid& grid, WorldPicture picture = {});
/// The world grid coloured by the free clearance seen above each cell (clearance.hpp): red where
/// floor was seen but nothing above it, through yellow, to green where the body's whole height was
/// seen free; obstacles dark red; a legend in the upper right corner. Cells never seen leave the base.
WorldPicture drawWorldClearance(const mapping::WorldGrid& grid, double body_height_m, WorldPicture picture = {});

/// A polyline of world points (a track) in `colour`, and markers.
void drawTrack(WorldPicture& picture, const std::vector<Eigen::Vector2d>& track_m, const cv::Scalar& colour, int thickness = 2);
void drawMarker(WorldPicture& picture, const Eigen::Vector2d& where_m, const cv::Scalar& colour, int size_px = 8);
void drawDot(WorldPicture& picture, const Eigen::Vector2d& where_m, const cv::Scalar& colour, int radius_px = 3);

}  // namespace stereonav::viz
