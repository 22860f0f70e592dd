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
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::mission {

/// One control cycle of a simulated mission: the truth beside what the stack believed and did.
struct TrackRow {
  double time_s;
  Pose3 truth, estimate;
  MotorCommand command;
  std::string layer;
};

struct MissionOutcome {
  behavior::MissionResult result;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< the goal at the end (a control may have moved it)
  double goal_error_m = 0;   ///< true distance from the goal at the stop
  double est_error_m = 0;    ///< estimated vs true position at the stop
  double path_length_m = 0;  ///< true distance driven
  std::optional<double> shortest_m;
  std::optional<sim::Collision> collision;
  std::vector<TrackRow> track;                           ///< with SimulatedMissionOptions::keep_track
  std::shared_ptr<const mapping::WorldGrid> world_grid;  ///< as the mission left it, with keep_track
  double wall_s = 0;
  /// Reached, truly within `threshold_m` of the goal, without a collision.
  bool success(double threshold_m = 0.2) const {
    return result.status == behavior::MissionStatus::kReached && goal_error_m <= threshold_m + 1e-9 && !collision;
  }
  double spl() const;  ///< success x shortest / max(shortest, driven)
};

struct SimulatedMissionOptions {
  std::uint64_t seed = 1;        ///< sensor noise and slip
  bool keep_track = false;       ///< record every cycle and keep the world grid (for the reports)
  std::vector<behavior::MissionObserver*> observers;  ///< called on the mission's thread
  behavior::MissionControl* control = nullptr;        ///< requests from other threads
  /// Called on the mission's thread after every cycle with the true pose (a viewer's true track).
  std::function<void(double time_s, const Pose3& truth)> on_truth;
};

/// Runs one mission from the world's start to `goal` on the simulator with realistic errors. Without
/// a goal (options.wait_for_goals) the robot waits for one through the control; shortest_m is that
/// of the first goal given here.
MissionOutcome simulateMission(const sim::World& world, const std::optional<Eigen::Vector2d>& goal,
                               const behavior::MissionOptions& options, const SimulatedMissionOptions& run = {});

}  // namespace stereonav::mission
