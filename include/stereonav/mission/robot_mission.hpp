#pragma once
// A mission on any robot behind RobotIO (the simulator, the serial robot, a replayed log), measured
// against a ground truth where there is one (TruthSource): what `run`, `replay` and the tests share.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::mission {

/// One control cycle of a mission: the truth (where known) beside what the stack believed and did.
struct TrackRow {
  double time_s;
  Pose3 truth, estimate;  ///< truth: the estimate's copy where there is no truth
  MotorCommand command;
  std::string layer;
};

/// Ground truth beside RobotIO, outside what the stack sees: the simulator's, or a simulated log's.
class TruthSource {
 public:
  virtual ~TruthSource() = default;
  virtual Pose3 truePose() const = 0;
  virtual double distanceTravelled() const = 0;
  virtual std::optional<sim::Collision> collision() const = 0;
};

struct MissionOutcome {
  behavior::MissionResult result;
  bool has_truth = true;                             ///< false on a real robot: the truth fields below are 0
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< the goal at the end (a control may have moved it)
  double goal_error_m = 0;                           ///< true distance from the goal at the stop
  double est_error_m = 0;                            ///< estimated vs true position at the stop
  double path_length_m = 0;                          ///< true distance driven
  std::optional<double> shortest_m;
  std::optional<sim::Collision> collision;
  std::vector<TrackRow> track;                           ///< with keep_track
  std::shared_ptr<const mapping::WorldGrid> world_grid;  ///< as the mission left it, with keep_track
  double wall_s = 0;
  long long faults_injected = 0;  ///< readings, cycles or commands the fault layer changed (docs/faults.md)
  sim::PeopleEvents people;       ///< the simulator's people (none elsewhere)
  /// Reached, truly within `threshold_m` of the goal, without a collision (by the estimate where
  /// there is no truth).
  bool success(double threshold_m = 0.2) const {
    return result.status == behavior::MissionStatus::kReached && goal_error_m <= threshold_m + 1e-9 && !collision;
  }
  double spl() const;  ///< success x shortest / max(shortest, driven)
};

struct MissionRun {
  bool keep_track = false;                            ///< record every cycle and keep the world grid (for the reports)
  std::vector<behavior::MissionObserver*> observers;  ///< called on the mission's thread
  behavior::MissionControl* control = nullptr;        ///< requests from other threads
  const TruthSource* truth = nullptr;                 ///< none on a real robot
  /// Called on the mission's thread after every cycle with the true pose (a viewer's true track).
  std::function<void(double time_s, const Pose3& truth)> on_truth;
};

/// Runs one mission on `io` from `start`; without a goal (options.wait_for_goals) the robot waits for
/// one through the control.
MissionOutcome runMission(RobotIO& io, const Pose2& start, const std::optional<Eigen::Vector2d>& goal,
                          const behavior::MissionOptions& options, const MissionRun& run);

}  // namespace stereonav::mission
