#pragma once
// What `run` and `replay` share: the run's inputs, the mission they make, the log's record of them
// (so that a replay rebuilds the very same mission), and the printed summary.
#include <optional>
#include <string>

#include "stereonav/behavior/mission.hpp"
#include "cli_flags.hpp"
#include "stereonav/io/mcap.hpp"
#include "stereonav/mission/robot_mission.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/robot/serial_port.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::app {

struct RunArgs {
  std::string world = "room", goal, goal_pixel, out = "stereonav-run";
  std::uint64_t seed = 1;
  double goal_threshold_m = 0.2, time_limit_s = 600;
  std::string estimator = mission::kMissionEstimator, config;
  std::string matcher = "sad";  ///< the stereo matcher, unless the config says
  std::string planner = "global";  ///< mission::kPlannerHelp
  std::string serve, token;  ///< the live view
  std::string foxglove;      ///< the Foxglove WebSocket bridge
  std::string record;        ///< an MCAP log of the run
  std::string robot = "sim"; ///< sim, serial (the config's board) or serial:PATH[@BAUD] (docs/protocol.md)
  std::string camera;        ///< a serial robot's stereo source (robot/stereo_source.hpp)
  std::string calib;         ///< its calibration
  double speed = 1.0;        ///< robot seconds per wall second with --serve
  bool time_limit_given = false;
  bool wait_for_goals = false;  ///< without --serve: a replay of a served run
  positioning::ComplexOptions complex = behavior::missionComplexOptions();
  std::string world_yaml;   ///< a replay's world file as it was recorded ("" = load `world`)
  std::string config_yaml;  ///< a replay's robot config as it was recorded
  FaultFlags faults;        ///< injected between the robot (simulated or real) and the stack
};

/// A real robot's devices, from the command line over the robot config's `robot` section.
struct RobotDevices {
  robot::SerialSpec port;
  std::string camera, calib;
};

struct RunSetup {
  sim::World world;
  behavior::MissionOptions options;
  std::optional<Eigen::Vector2d> goal;
  std::optional<RobotDevices> devices;  ///< --robot serial
};

/// The world, the mission options and the goal of `a`, every input checked (throws Error).
RunSetup prepareRun(const RunArgs& a);

/// The log's kRunMetadata record of `a` (the config and a world file's text included).
io::mcap::KeyValues runInfo(const RunArgs& a, const RunSetup& setup);
/// `a` rebuilt from a log's kRunMetadata record (throws Error naming the missing key).
RunArgs runArgsFromInfo(const io::mcap::KeyValues& info, const std::string& log_name);

/// The log's kOutcomeMetadata record: the status and, in the simulator, the truth at the stop.
io::mcap::KeyValues outcomeInfo(const mission::MissionOutcome& m);

void printOutcome(const mission::MissionOutcome& m, const behavior::MissionOptions& o);

}  // namespace stereonav::app
