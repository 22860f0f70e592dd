#include "stereonav/mission/sim_view.hpp"

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::mission {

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

Eigen::Vector2d goalFromPixel(const sim::World& world, const behavior::MissionOptions& o, int u, int v, std::uint64_t seed) {
  const SimView view = viewFrom(world, world.start, 0.0, o.tilt_rad);
  const sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  sim::RenderedStereo r;
  renderView(renderer, view, seed, r);
  if (!r.left.contains(u, v)) {
    throw Error(fmt::format("--goal-pixel {},{}: outside the {}x{} left image", u, v, r.left.width(), r.left.height()));
  }
  stereo::StereoMatcher matcher(o.perception.matcher);
  const DisparityImage d = matcher.compute(r.left, r.right);
  const auto p = perception::pixelToWorld(d, r.geometry, u, v, view.level(), view.robot, o.wheel_radius_m);
  if (!p) {
    throw Error(fmt::format("--goal-pixel {},{}: no valid disparity there (a weakly textured or occluded spot); pick a "
                            "textured pixel of `stereonav sim render --tilt {:.0f}`'s left.png",
                            u, v, o.tilt_rad * 180 / 3.14159265358979))
        ;
  }
  return p->head<2>();
}

}  // namespace stereonav::mission
