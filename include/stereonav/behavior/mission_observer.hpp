#pragma once
// What a running mission tells the outside: one record per control cycle, per mapped frame and per
// plan, and the end. Observers are called on the mission's own thread, in the order they were added;
// what they are handed lives only for the call (copy what you keep). A progress bar, the reports,
// the frames written to disk, a viewer and a recorder are all observers.
#include <functional>
#include <string>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/core/pose.hpp"
#include "stereonav/core/robot_io.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/planning/arc_planner.hpp"
#include "stereonav/positioning/estimator.hpp"

namespace stereonav::behavior {

struct MissionResult;

/// One control cycle, for trajectories and progress.
struct CycleRecord {
  double time_s = 0;
  Pose3 estimated;
  MotorCommand command;
  std::string layer;  ///< which behaviour commanded ("calibrate" in the calibration turn, "look around"
                      ///< in the head's look-around after it, "hold" while an emergency stop holds the
                      ///< robot, "wait" while waiting for a goal)
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< the goal being driven to (world)
  bool has_goal = true;
  int goals_reached = 0;
  positioning::EstimatorStats positioning;  ///< the compass readings and camera headings used so far
  double stack_ms = 0;  ///< the stack's own time in this cycle (sensing to command; 0 in the calibration turn)
};

/// One mapped frame, for pictures: the images, the remembered local map and the arcs checked on it.
struct FrameRecord {
  double time_s = 0;
  const ImageU8* left = nullptr;
  const DisparityImage* disparity = nullptr;
  const mapping::TerrainMap* window = nullptr;  ///< the remembered window the arcs were checked on
  const planning::Plan* plan = nullptr;
  const planning::ArcPlanner* planner = nullptr;
  Eigen::Vector2d goal_level = Eigen::Vector2d::Zero();
  Pose3 estimated;  ///< the pose the frame was mapped from
  perception::StageTimes times;  ///< this frame's stages
  double fuse_ms = 0;            ///< registration on the world grid, fusion and window
  const mapping::WorldGrid* world_grid = nullptr;  ///< with this frame fused
  double route_ms = 0;                            ///< the global planner's search
};

/// One plan: which arc was chosen of the 23 and why each other one was not (the verdicts).
struct PlanRecord {
  double time_s = 0;
  Pose3 estimated;                       ///< the pose the plan was made from
  Eigen::Vector2d goal_level = Eigen::Vector2d::Zero();
  const planning::Plan* plan = nullptr;  ///< status, chosen arc, one verdict per arc
  const planning::ArcPlanner* planner = nullptr;
  bool direct_path_clear = false;        ///< the goal seeker may drive straight to the goal
};

/// A goal the mission took up (the first one, or one sent through MissionControl).
struct GoalRecord {
  double time_s = 0;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
};

class MissionObserver {
 public:
  virtual ~MissionObserver() = default;
  virtual void onGoal(const GoalRecord&) {}
  virtual void onCycle(const CycleRecord&) {}
  virtual void onFrame(const FrameRecord&) {}
  virtual void onPlan(const PlanRecord&) {}
  /// Once, after the motors were stopped: the result and the world grid as the mission left it.
  virtual void onEnd(const MissionResult&, const mapping::WorldGrid&) {}
};

/// An observer made of functions (any may be empty), for short uses and tests.
struct CallbackObserver final : MissionObserver {
  std::function<void(const CycleRecord&)> cycle;
  std::function<void(const FrameRecord&)> frame;
  std::function<void(const PlanRecord&)> plan;
  std::function<void(const MissionResult&, const mapping::WorldGrid&)> end;
  void onCycle(const CycleRecord& r) override {
    if (cycle) cycle(r);
  }
  void onFrame(const FrameRecord& r) override {
    if (frame) frame(r);
  }
  void onPlan(const PlanRecord& r) override {
    if (plan) plan(r);
  }
  void onEnd(const MissionResult& r, const mapping::WorldGrid& g) override {
    if (end) end(r, g);
  }
};

}  // namespace stereonav::behavior
