#include "map_setup.hpp"

#include "stereo_pipeline.hpp"

#include <cmath>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/sim/ground_truth.hpp"

namespace stereonav::app {

void addPipelineFlags(CLI::App& cmd, perception::FramePipelineOptions& o) {
  addMatcherFlags(cmd, o.matcher);
  cmd.add_option("--cell", o.window.cell_m, "grid cell size [m]")->capture_default_str();
  cmd.add_option("--range", o.window.range_m, "map window ahead of the robot [m]")->capture_default_str();
  cmd.add_option("--slope-limit", o.obstacles.slope_limit_deg, "steepest drivable slope [deg] (eq. 13)")->capture_default_str();
  cmd.add_option("--step-limit", o.obstacles.step_limit_m, "highest climbable step [m] (the paper's high limit)")
      ->capture_default_str();
  cmd.add_option("--overhang-limit", o.obstacles.overhang_limit_m,
                 "lowest overhang the robot passes under [m] (the paper's low limit)")
      ->capture_default_str();
  cmd.add_flag_callback("--no-noise-widening", [&o] { o.obstacles.noise_k_sigma = 0; },
                        "the paper's fixed thresholds (no widening with the stereo error at range)");
  cmd.add_option_function<std::string>(
         "--rule",
         [&o](const std::string& s) {
           const auto r = planning::selectionRuleFromString(s);
           if (!r) throw CLI::ValidationError("--rule", "'" + s + "': use nearest or scored");
           o.planner.rule = *r;
         },
         "arc selection: nearest (the paper's) or scored (goal, clearance, heading)")
      ->default_str("nearest");
  cmd.add_flag("--unknown-passable", o.planner.unknown_is_passable, "let arcs cross unknown cells");
  cmd.add_option("--arc-length", o.planner.arc_length_m, "length of each arc [m]")->capture_default_str();
  cmd.add_option("--stride", o.pixel_stride, "use every n-th pixel in u and v for the grid")->capture_default_str();
}

mapping::FrameTransform SimView::level() const {
  return mapping::cameraToLevel(geometry::CameraMount{}, pan_rad, tilt_rad, robot.pitch_rad, robot.roll_rad,
                                sim::RobotGeometry{}.wheel_radius_m);
}

SimView viewFrom(const sim::World& world, const Pose2& where, double pan_rad, double tilt_rad) {
  return SimView{sim::poseOnTerrain(world, sim::RobotGeometry{}, where), pan_rad, tilt_rad};
}

void renderView(const sim::StereoRenderer& renderer, const SimView& v, std::uint64_t noise_seed, sim::RenderedStereo& out) {
  renderer.render(geometry::robotToWorld(v.robot) * geometry::cameraToRobot(geometry::CameraMount{}, v.pan_rad, v.tilt_rad),
                  noise_seed, out);
}

void requireFreeSpot(const sim::World& world, const Eigen::Vector2d& where, const char* flag) {
  if (!world.inside(where.x(), where.y())) {
    throw Error(fmt::format("{} ({}, {}) lies outside world '{}' ([{}, {}] x [{}, {}])", flag, where.x(), where.y(),
                            world.name, world.x_min_m, world.x_max_m, world.y_min_m, world.y_max_m));
  }
  const sim::TraversabilityGrid truth = sim::trueTraversability(world, sim::RobotGeometry{}, 0.05);
  if (truth.at(where.x(), where.y()) == sim::TrueCell::kObstacle) {
    throw Error(fmt::format("{} ({}, {}) is inside an obstacle of world '{}': pick a free spot (stereonav sim show)",
                            flag, where.x(), where.y(), world.name));
  }
}

positioning::EstimatorKind parseEstimatorKind(const std::string& name) {
  const auto kind = positioning::estimatorKindFromString(name);
  if (!kind) throw Error(fmt::format("--estimator '{}': use one of {}", name, positioning::estimatorKindNames()));
  return *kind;
}

}  // namespace stereonav::app
