#include "stereonav/mission/setup.hpp"

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::mission {

config::RobotConfig robotConfig(const std::string& path, const config::RobotConfig& flags) {
  if (!path.empty()) return config::loadRobotConfig(path, flags);  // validated there
  flags.validate();
  return flags;
}

positioning::OdometryGeometry nominalOdometry(const sim::RobotGeometry& robot) {
  positioning::OdometryGeometry odo;
  odo.wheel_base_m = robot.wheel_base_m;
  odo.left_wheel_radius_m = odo.right_wheel_radius_m = robot.wheel_radius_m;
  odo.ticks_per_rev = robot.encoder_ticks_per_rev;
  odo.counter_bits = robot.encoder_counter_bits;
  return odo;
}

positioning::EstimatorKind parseEstimatorKind(const std::string& name) {
  const auto kind = positioning::estimatorKindFromString(name);
  if (!kind) throw Error(fmt::format("--estimator '{}': use one of {}", name, positioning::estimatorKindNames()));
  return *kind;
}

stereo::MatcherKind parseMatcherKind(const std::string& name) {
  const auto kind = stereo::matcherKindFromString(name);
  if (!kind) throw Error(fmt::format("--matcher '{}': use sad or sgm", name));
  return *kind;
}

void applyPlannerName(behavior::MissionOptions& options, const std::string& name) {
  if (name != "global" && name != "paper") throw Error(fmt::format("--planner '{}': use global or paper", name));
  options.global_planner.enabled = name == "global";
}

std::string_view plannerName(const behavior::MissionOptions& options) {
  return options.global_planner.enabled ? "global" : "paper";
}

behavior::MissionOptions defaultMissionOptions() {
  behavior::MissionOptions o;
  const sim::RobotGeometry robot;
  o.odometry = nominalOdometry(robot);
  o.wheel_radius_m = robot.wheel_radius_m;
  return o;
}

namespace {

/// What the command's flags say of positioning, before a config overlays it.
config::RobotConfig positioningFlags(const behavior::MissionOptions& options, const std::string& estimator,
                                     const positioning::ComplexOptions& complex) {
  return {parseEstimatorKind(estimator), options.odometry, complex, options.ekf, {}, options.perception.matcher.kind,
          options.moving_tracker.enabled, options.watch_between_paces, options.look_at_lost_m > 0};
}

void applyPositioning(behavior::MissionOptions& options, const config::RobotConfig& robot) {
  options.estimator = robot.estimator;
  options.odometry = robot.odometry;
  options.complex = robot.complex;
  options.ekf = robot.ekf;
  options.perception.matcher.kind = robot.matcher;
  options.moving_tracker.enabled = robot.moving_tracker;
  behavior::watchForPeople(options, robot.watch_between_paces);
  behavior::lookForStandingPeople(options, robot.look_where_people_stood);
  options.validate();
}

}  // namespace

config::RobotConfig applyRobotConfig(behavior::MissionOptions& options, const std::string& config_path,
                                     const std::string& estimator, const positioning::ComplexOptions& complex) {
  config::RobotConfig c = robotConfig(config_path, positioningFlags(options, estimator, complex));
  applyPositioning(options, c);
  return c;
}

config::RobotConfig applyRobotConfigText(behavior::MissionOptions& options, std::string_view yaml,
                                         const std::string& source, const std::string& estimator,
                                         const positioning::ComplexOptions& complex) {
  config::RobotConfig c = config::parseRobotConfig(yaml, source, positioningFlags(options, estimator, complex));
  applyPositioning(options, c);
  return c;
}

}  // namespace stereonav::mission
