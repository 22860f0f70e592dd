#pragma once
// One view mapped as the mission maps it (the paper's Fig. 5-6, and what the mission plans on): a
// frame's local map and arc fan, the world grid with the head's scan fused first, and the remembered
// window around the robot with its own plan. What `stereonav map` shows and writes.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "stereonav/mission/sim_view.hpp"
#include "stereonav/perception/frame_pipeline.hpp"

namespace stereonav::mission {

struct ViewMapInput {
  SimView view;                         ///< where the robot stands, where its head points
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< world
  const sim::World* world = nullptr;    ///< rendered by the simulator when given (then also its extents)
  std::vector<double> scan_pan_deg;     ///< with a world: head pans fused into the world grid first ...
  /// ... with map.require_clearance each also at this tilt, as the mission's look-up frames, and the
  /// view's own pan at it too (what hangs above the cells at the robot's height is out of view at 30
  /// degrees: clearance.hpp).
  std::optional<double> scan_look_up_tilt_rad = behavior::MissionOptions{}.look_up_tilt_rad;
  std::uint64_t seed = 1;               ///< the renderer's noise
  ImageU8 left, right;                  ///< without a world: a recorded rectified pair
  RectifiedGeometry geometry;
};

struct ViewMap {
  std::unique_ptr<perception::FramePipeline> pipeline;  ///< the frame: disparity, local map, times, arcs
  planning::Plan frame_plan;            ///< the arcs checked on the frame alone
  std::optional<mapping::WorldGrid> world_grid;
  mapping::TerrainMap window;           ///< the remembered window (the scan and the frame fused)
  planning::Plan window_plan;           ///< the arcs checked on it, as the mission plans
  ImageU8 left;
  Eigen::Vector2d goal_level = Eigen::Vector2d::Zero();
  int frames_fused = 1;
};

/// Maps the view. Throws Error on a head angle out of reach.
ViewMap mapView(const ViewMapInput& input, const perception::FramePipelineOptions& options);

/// arcs.csv: one row per arc (docs/formats.md).
std::string arcsCsv(const planning::ArcPlanner& planner, const planning::Plan& plan, const mapping::GridGeometry& grid);

/// Writes DIR/local_map.png, window_map.png, world_map.png, left.png, disparity.png and arcs.csv.
void writeViewMap(const std::filesystem::path& dir, const ViewMap& map, const ViewMapInput& input);

}  // namespace stereonav::mission
