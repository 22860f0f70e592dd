#include "mission_runner.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "map_setup.hpp"
#include "robot_setup.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/sim/ground_truth.hpp"

namespace stereonav::app {

double MissionOutcome::spl() const {
  if (!success() || !shortest_m) return 0.0;
  return *shortest_m / std::max(*shortest_m, path_length_m);
}

behavior::MissionOptions defaultMissionOptions() {
  behavior::MissionOptions o;
  const sim::RobotGeometry robot;
  o.odometry = nominalOdometry(robot);
  o.wheel_radius_m = robot.wheel_radius_m;
  return o;
}

void applyRobotConfig(behavior::MissionOptions& options, const std::string& config_path, const std::string& estimator,
                      const positioning::ComplexOptions& complex) {
  const config::RobotConfig robot =
      robotConfig(config_path, {parseEstimatorKind(estimator), options.odometry, complex, options.ekf});
  options.estimator = robot.estimator;
  options.odometry = robot.odometry;
  options.complex = robot.complex;
  options.ekf = robot.ekf;
  options.validate();
}

Eigen::Vector2d goalFromPixel(const sim::World& world, const behavior::MissionOptions& o, int u, int v, std::uint64_t seed) {
  const SimView view = viewFrom(world, world.start, 0.0, o.tilt_rad);
  const sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  sim::RenderedStereo r;
  renderView(renderer, view, seed, r);
  if (!r.left.contains(u, v)) {
    throw Error(fmt::format("--goal-pixel {},{}: outside the {}x{} left image", u, v, r.left.width(), r.left.height()));
  }
  stereo::SadMatcher matcher(o.perception.matcher);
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

MissionOutcome simulateMission(const sim::World& world, const Eigen::Vector2d& goal, const behavior::MissionOptions& options,
                               std::uint64_t seed, bool keep_track,
                               const std::function<void(const behavior::CycleRecord&, const sim::SimulatedRobotIO&)>& on_cycle,
                               const std::function<void(const behavior::FrameRecord&)>& on_frame,
                               const std::function<void(const mapping::WorldGrid&)>& at_end) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::World w = world;
  w.goal = goal;
  sim::SimulationOptions so;
  so.seed = seed;
  sim::SimulatedRobotIO io(w, so);
  behavior::Mission mission(io, options, w.start, goal);
  MissionOutcome out;
  out.shortest_m = sim::shortestPathLength(w, so.robot);
  const auto cycle = [&](const behavior::CycleRecord& c) {
    if (keep_track) out.track.push_back(TrackRow{c.time_s, io.robot().truePose(), c.estimated, c.command, c.layer});
    if (on_cycle) on_cycle(c, io);
  };
  out.result = mission.run(cycle, on_frame);
  const Pose3& t = io.robot().truePose();
  out.goal_error_m = std::hypot(t.x_m - goal.x(), t.y_m - goal.y());
  out.est_error_m = std::hypot(t.x_m - out.result.final_estimate.x_m, t.y_m - out.result.final_estimate.y_m);
  out.path_length_m = io.robot().distanceTravelled();
  out.collision = io.robot().collision();
  if (at_end) at_end(mission.worldGrid());
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace stereonav::app
