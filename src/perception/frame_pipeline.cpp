#include "stereonav/perception/frame_pipeline.hpp"

#include <chrono>
#include <cmath>

#include "stereonav/core/validate.hpp"
#include "stereonav/mapping/clearance.hpp"

namespace stereonav::perception {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

}  // namespace

std::optional<Eigen::Vector3d> pixelToWorld(const DisparityImage& disparity, const RectifiedGeometry& g, int u, int v,
                                            const mapping::FrameTransform& level, const Pose3& robot, double wheel_radius_m) {
  if (!disparity.contains(u, v)) return std::nullopt;
  const float d = disparity(u, v);
  if (!std::isfinite(d)) return std::nullopt;
  const double z = g.depthFromDisparity(d);  // eq. 10
  if (!(z > 0)) return std::nullopt;
  const Eigen::Vector3d cam(z * (u - g.cx_px) / g.focal_px, z * (v - g.cy_px) / g.focal_px, z);  // eq. 11
  const Eigen::Vector3d p = level.camera_to_level * cam;  // eq. 12, levelled
  const Eigen::Vector2d w = PlanarFrame(robot.planar()).toWorld(p.head<2>());
  return Eigen::Vector3d(w.x(), w.y(), robot.z_m - wheel_radius_m + p.z());
}

std::uint16_t FramePipelineOptions::requiredBodyBands() const {
  return require_clearance ? mapping::bodyBands(obstacles) : 0;
}

void FramePipelineOptions::validate() const {
  matcher.validate();
  window.validate();
  obstacles.validate();
  occlusion.validate();
  planner.validate();
  requireThat(observe_clearance || !require_clearance, "map.require_clearance", "true", "with map.observe_clearance on");
  requireThat(pixel_stride >= 1 && pixel_stride <= 16, "map.pixel_stride", pixel_stride, "in [1, 16]");
  requireThat(disparity_sigma_px >= 0 && disparity_sigma_px <= 5, "map.disparity_sigma_px", disparity_sigma_px,
              "in [0, 5] px");
}

FramePipeline::FramePipeline(const FramePipelineOptions& options)
    : options_((options.validate(), options)),
      matcher_(options.matcher),
      grid_(options.window.geometry()),
      planner_(options.window.geometry(), options.planner) {
  mapping::OcclusionOptions occlusion = options_.occlusion;
  if (occlusion.near_from_column_px < 0) {
    occlusion.near_from_column_px = options_.matcher.disparityEnd();
  }
  grid_.setOcclusion(occlusion);
}

void FramePipeline::process(const ImageU8& left, const ImageU8& right, const RectifiedGeometry& geometry,
                            const mapping::FrameTransform& frame, const Eigen::Vector2d& goal) {
  const auto t0 = Clock::now();
  matcher_.compute(left, right, disparity_);
  const double match_ms = msSince(t0);
  mapAndPlan(disparity_, geometry, frame, goal);
  times_.match_ms = match_ms;
}

void FramePipeline::mapAndPlan(const DisparityImage& disparity, const RectifiedGeometry& geometry,
                               const mapping::FrameTransform& frame, const Eigen::Vector2d& goal) {
  times_ = StageTimes{};
  auto t = Clock::now();
  grid_.clear();
  grid_.addDisparity(disparity, geometry, frame, options_.pixel_stride, options_.disparity_sigma_px);
  times_.grid_ms = msSince(t);
  t = Clock::now();
  mapping::buildTerrainMap(grid_, options_.obstacles, terrain_);
  if (options_.observe_clearance) {
    mapping::observeClearance(disparity, geometry, frame, options_.obstacles, options_.disparity_sigma_px, terrain_,
                              clearance_scratch_);
  }
  times_.evaluate_ms = msSince(t);
  planOn(terrain_, goal);
}

void FramePipeline::planOn(const mapping::TerrainMap& map, const Eigen::Vector2d& goal, const planning::EndCost& end_cost) {
  const auto t = Clock::now();
  planner_.plan(map, goal, plan_, end_cost);
  times_.plan_ms = msSince(t);
}

}  // namespace stereonav::perception
