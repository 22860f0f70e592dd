#pragma once
// A mission in the simulator, measured against its ground truth: what `run`, `bench-nav` and the
// tests share. The stack sees only RobotIO; this wrapper reads the truth beside it.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/mission/robot_mission.hpp"
#include "stereonav/robot/faults.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::mission {

struct SimulatedMissionOptions {
  std::uint64_t seed = 1;        ///< sensor noise and slip
  bool keep_track = false;       ///< record every cycle and keep the world grid (for the reports)
  std::vector<behavior::MissionObserver*> observers;  ///< called on the mission's thread
  behavior::MissionControl* control = nullptr;        ///< requests from other threads
  /// Called on the mission's thread after every cycle with the true pose (a viewer's true track).
  std::function<void(double time_s, const Pose3& truth)> on_truth;
  /// Wraps the simulator's RobotIO (behind the faults) before the mission is given it (a recorder,
  /// which so records what the stack sensed); empty: none.
  std::function<std::unique_ptr<RobotIO>(RobotIO& simulator)> wrap_io;
  /// Faults injected between the simulator and the stack (docs/faults.md), drawn from the seed.
  robot::FaultSpec faults;
};

/// Runs one mission from the world's start to `goal` on the simulator with realistic errors. Without
/// a goal (options.wait_for_goals) the robot waits for one through the control; shortest_m is that
/// of the first goal given here.
MissionOutcome simulateMission(const sim::World& world, const std::optional<Eigen::Vector2d>& goal,
                               const behavior::MissionOptions& options, const SimulatedMissionOptions& run = {});

}  // namespace stereonav::mission
