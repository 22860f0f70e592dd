#pragma once
// One cycle of the paper's perception chain (DESIGN.md data flow): a rectified pair -> SAD disparity
// (eq. 9) -> 3D points in the level robot frame (eq. 10-12) -> local grid -> obstacle evaluation and
// the robot-size mask (§III.C, §IV.A) -> the arc fan and the chosen arc (§IV.B). Every buffer is kept
// from cycle to cycle; each stage is timed (wall clock, for reports only).
#include <cstdint>
#include <optional>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/planning/arc_planner.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::perception {

/// What a robot runs: the robust preset of either matcher over 128 disparities (SAD unless chosen).
inline stereo::MatcherOptions robotMatcher(stereo::MatcherKind kind = stereo::MatcherKind::kSad) {
  stereo::MatcherOptions o;
  o.kind = kind;
  o.setRange(0, 128);
  return o.makeRobust();
}

struct FramePipelineOptions {
  /// A robot runs the robust preset, over 128 disparities: at 30 degrees tilt the ground at the bottom
  /// of the image is about 0.5 m away, d = B f / z = 118 px.
  stereo::MatcherOptions matcher = robotMatcher();
  mapping::WindowOptions window;
  mapping::ObstacleOptions obstacles;
  mapping::OcclusionOptions occlusion;  ///< obstacles inferred from holes in the disparity
  planning::ArcPlannerOptions planner;
  int pixel_stride = 1;             ///< every n-th pixel in u and v goes into the grid
  double disparity_sigma_px = 0.25; ///< the matcher's disparity noise, for the range-widened thresholds
  /// Beyond the paper: which height bands above each cell the frame saw free (clearance.hpp), kept by
  /// the world grid and drawn (off: every band is taken as free, as the paper does) ...
  bool observe_clearance = true;
  /// ... and required: the world grid makes a cell Passable only when the body's whole height above
  /// it was seen free. Off by default: with the head's present schedule (30 degrees down, every other
  /// frame 12 degrees, the calibration turn at 30) it costs missions more than it saves
  /// (docs/mapping.md, "What hangs above a cell").
  bool require_clearance = false;
  /// The bands a world grid fed by this pipeline requires (WorldGridOptions::body_bands).
  std::uint16_t requiredBodyBands() const;
  void validate() const;
};

struct StageTimes {
  double match_ms = 0, grid_ms = 0, evaluate_ms = 0, plan_ms = 0;
  double total() const { return match_ms + grid_ms + evaluate_ms + plan_ms; }
  StageTimes& operator+=(const StageTimes& o) {
    match_ms += o.match_ms, grid_ms += o.grid_ms, evaluate_ms += o.evaluate_ms, plan_ms += o.plan_ms;
    return *this;
  }
  /// The mean of a sum over n frames.
  StageTimes per(double n) const { return {match_ms / n, grid_ms / n, evaluate_ms / n, plan_ms / n}; }
};

/// Goal picking by pixel (the paper's way): the world point seen at left pixel (u, v) through its
/// disparity (eq. 10-12, then the robot's pose); nullopt outside the image or on an invalid disparity.
std::optional<Eigen::Vector3d> pixelToWorld(const DisparityImage& disparity, const RectifiedGeometry& geometry, int u_px,
                                            int v_px, const mapping::FrameTransform& level, const Pose3& robot,
                                            double wheel_radius_m);

class FramePipeline {
 public:
  explicit FramePipeline(const FramePipelineOptions& options = {});

  /// From a rectified pair: matches, then mapAndPlan().
  void process(const ImageU8& left, const ImageU8& right, const RectifiedGeometry& geometry,
               const mapping::FrameTransform& frame, const Eigen::Vector2d& goal_level_m);
  /// From a disparity image (the BM_MapAndPlan path): grid, evaluation, mask, arcs.
  void mapAndPlan(const DisparityImage& disparity, const RectifiedGeometry& geometry,
                  const mapping::FrameTransform& frame, const Eigen::Vector2d& goal_level_m);
  /// Plans again on another map of the same window (e.g. the world grid's window, mask applied).
  void planOn(const mapping::TerrainMap& map, const Eigen::Vector2d& goal_level_m, const planning::EndCost& end_cost = {});

  const DisparityImage& disparity() const { return disparity_; }
  const mapping::LocalGrid& grid() const { return grid_; }
  const mapping::TerrainMap& terrain() const { return terrain_; }
  const planning::Plan& plan() const { return plan_; }
  const planning::ArcPlanner& planner() const { return planner_; }
  const StageTimes& times() const { return times_; }
  const FramePipelineOptions& options() const { return options_; }

 private:
  FramePipelineOptions options_;
  stereo::StereoMatcher matcher_;
  mapping::LocalGrid grid_;
  planning::ArcPlanner planner_;
  DisparityImage disparity_;
  mapping::TerrainMap terrain_;
  planning::Plan plan_;
  StageTimes times_;
  std::vector<float> clearance_scratch_;
};

}  // namespace stereonav::perception
