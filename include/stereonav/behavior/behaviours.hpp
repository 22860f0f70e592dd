#pragma once
// §V, Fig. 7: behaviour layers arbitrated by priority (subsumption). Each layer looks at the same
// Situation and either proposes a command or stays silent; the highest active layer wins:
//   survive  >  goal reached  >  avoid + path planning (with recovery)  >  goal seeking.
// Positioning (complex positioning) feeds every layer the estimated pose; goal picking sets the goal.
// Each layer is a plain class with its own tests.
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/robot_io.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/planning/arc_planner.hpp"

namespace stereonav::behavior {

/// Why a mission ended (or kRunning).
enum class MissionStatus { kRunning, kReached, kCollision, kSensorFault, kEmergencyStop, kTimeout, kUnreachable, kStopped };
std::string_view toString(MissionStatus s);

/// What the moving tracker keeps (mapping::MovingTrack), as a disc in the robot's level frame.
struct TrackedDisc {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();  ///< where it is predicted now
  double radius_m = 0.0;
};

/// What every layer sees in a cycle.
struct Situation {
  double time_s = 0;
  Pose3 pose;                    ///< estimated (the positioning layer)
  double distance_m = 0;         ///< estimated distance travelled
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< world
  bool bumper = false;           ///< a collision was felt
  int bumper_cycles = 0;         ///< cycles in a row the bumper has been pressed, this one included
  bool emergency_stop = false;
  double seconds_since_encoders = 0;  ///< age of the last good encoder reading
  bool camera_blind = false;          ///< the latest stereo pair shows nothing (a flat image) ...
  bool camera_out_of_sync = false;    ///< ... or its two images are of two moments (pair_sync.hpp)
  double seconds_camera_blind = 0;    ///< ... since the first such pair in a row
  bool wheel_stalled = false;         ///< a wheel did not turn as commanded: stand, then try again
  bool wheel_given_up = false;        ///< ... again and again: the mission ends
  bool moving_ahead = false;          ///< something moved into the way ahead lately: wait (MissionOptions::moving_min_cells)
  /// The latest plan has no feasible arc, but would have one without what the moving tracker keeps
  /// (a person in the way, or stopped for the robot): give way and wait, not a recovery.
  bool blocked_by_moving = false;
  bool pose_valid = true;        ///< the estimator's pose is finite
  /// The moving tracker's tracks and those it recalls (MovingTracker::lost) that were seen standing,
  /// in the level frame of `pose`: a back-up does not reverse into one.
  std::vector<TrackedDisc> tracks;
  /// The latest plan on the remembered map around the robot (nullopt before the first frame).
  const planning::Plan* plan = nullptr;
  const planning::ArcPlanner* planner = nullptr;
  const mapping::TerrainMap* map = nullptr;  ///< level frame of the pose the plan was made from
  bool direct_path_clear = false;  ///< the straight line to the goal crosses only Passable cells of the map
  /// The global planner's route from the robot (planning::GlobalPlanner): its cost in metres,
  /// infinity when every route is blocked by seen obstacles, NaN without a global planner ...
  double route_cost_m = std::numeric_limits<double>::quiet_NaN();
  /// ... and a point about a metre along it (world frame), which way a recovery turns.
  std::optional<Eigen::Vector2d> route_ahead_m;
  /// Seconds the route has been blocked in a row (0 while one leads to the goal).
  double seconds_route_blocked = 0;
  /// Seconds since the moving tracker last saw something standing move (infinity: never).
  double seconds_since_people = std::numeric_limits<double>::infinity();
  double goalDistance() const { return (goal_m - Eigen::Vector2d(pose.x_m, pose.y_m)).norm(); }
  /// The goal in the robot's level frame.
  Eigen::Vector2d goalLevel() const;
};

struct Proposal {
  MotorCommand command;
  std::string reason;  ///< for reports
  MissionStatus ends = MissionStatus::kRunning;  ///< a layer that ends the mission says how
};

/// Survive: stop and hold on a collision, a sensor timeout or fault, an emergency stop, a time limit.
struct SurviveOptions {
  double sensor_timeout_s = 0.5;
  double time_limit_s = 600.0;
  /// A press stops the robot at once; pressed this many cycles in a row it is a collision that ends
  /// the mission. One cycle alone is a bumper's chatter (bumper_chatter, docs/faults.md): the robot,
  /// standing, goes on when it is released.
  int bumper_confirm_cycles = 2;
  /// A camera that shows nothing (perception/camera_health.hpp) stops the robot until it sees again;
  /// blind for longer than this, the mission ends as a sensor fault.
  double camera_timeout_s = 30.0;
  /// ... but only once it has been blind this long: a pair or two washed out (a lamp in view, an
  /// exposure that overshoots) is no reason to stop a plan checked on the map, which the robot
  /// drives on between mapped frames anyway; stopping at each of them broke off every recovery's
  /// back-up (camera_overexposed, docs/faults.md).
  double camera_blind_grace_s = 0.4;
  void validate() const;
};
class Survive {
 public:
  explicit Survive(const SurviveOptions& o = {}) : o_(o) { o_.validate(); }
  std::optional<Proposal> propose(const Situation& s) const;

 private:
  SurviveOptions o_;
};

/// Goal picking's end: stop inside the goal threshold. The robot drives on inside it while it still
/// closes in (to its closest approach, or within `arrival_m`), so it stops nearer than the threshold.
struct GoalOptions {
  double threshold_m = 0.2;   ///< the paper's preset threshold
  double arrival_m = 0.03;
  double slow_radius_m = 0.6; ///< goal seeking slows down inside this
  double speed_mps = 0.3;
  double max_omega_radps = 1.0;
  void validate() const;
};
class GoalSeek {
 public:
  explicit GoalSeek(const GoalOptions& o = {}) : o_(o) { o_.validate(); }
  /// Stop, the mission done, once inside the threshold and no longer closing in (call every cycle).
  std::optional<Proposal> reached(const Situation& s);
  /// A heading controller straight to the goal (the avoid layer overrides it unless the way is clear).
  std::optional<Proposal> propose(const Situation& s) const;
  /// A new goal: closing in starts afresh.
  void reset() { last_distance_m_ = 1e300; }

 private:
  GoalOptions o_;
  double last_distance_m_ = 1e300;
};

/// Avoid + path planning: drives the planner's chosen arc; when no arc is feasible, recovers (turns in
/// place towards the side of the goal, or of the global route where there is one, then backs up
/// where the map behind is free), and
/// gives up (unreachable) after `max_recoveries` without progress. Damps oscillation by keeping the
/// previous arc while it stays feasible and within `keep_margin_m` of the best end distance.
struct AvoidOptions {
  double recovery_turn_rad = 0.6;   ///< per recovery step (replanned after each)
  double recovery_omega_radps = 0.6;
  double backup_m = 0.2;
  double backup_speed_mps = 0.1;
  /// Consecutive steps without a feasible arc before 'unreachable'. Without
  /// `count_steps_blocked_by_moving`, a step whose plan would have had one without what moves
  /// (Situation::blocked_by_moving) does not count: people pacing about the robot are not a dead
  /// end (no_progress_s still bounds the wait). Counted by default (docs/planning.md, "The
  /// held-out crowd worlds"); behavior::nearCone turns the count off.
  int max_recoveries = 24;
  bool count_steps_blocked_by_moving = true;
  double keep_margin_m = 0.05;
  /// 'unreachable' when the goal distance (the route's cost, with a global planner) has not improved
  /// by 0.2 m for this long; a route that grows by more than `route_change_m` (the map showed the
  /// way blocked) starts the clock afresh.
  double no_progress_s = 90.0;
  double route_change_m = 1.0;
  /// 'unreachable' when every route to the goal has been blocked by seen obstacles this long ...
  double blocked_route_s = 3.0;
  /// ... or this long while something standing was seen move in the last `people_about_s`: a
  /// person may stand in the way, or have left the cells they stood on obstacles where the camera
  /// does not look again (one who walked over the goal and then towards the robot hides them).
  double blocked_route_people_s = 20.0;
  double people_about_s = 30.0;
  /// An obstacle cell this near makes a recovery back up before it turns: half the 30 cm body's
  /// diagonal (what its corners sweep turning in place), and half a 10 cm cell.
  double turn_sweep_radius_m = 0.26;
  /// A plan blocked only by what moves (Situation::blocked_by_moving) makes the robot give way: back
  /// up `yield_backup_m` where the map behind is free (a person who stopped for the robot walks on
  /// once it is 0.3 m off), then stand, for at most `max_yield_s` in a row before recovering as
  /// usual; these plans are not recoveries. 0 s = recover at once (behavior::watchForPeople(o, false)).
  double yield_backup_m = 0.2;
  double max_yield_s = 20.0;
  /// With `backup_checks_tracks` (off by default: docs/planning.md, "Backing up", has what it
  /// measured), no back-up while a track (Situation::tracks) lies behind the wheel axis within its radius and
  /// this margin of the strip the body would back into. The camera cannot see behind, and the map
  /// there is what was seen before a person stepped in; a person nearer than the matcher's near limit
  /// is tracked on the nearest floor in view, up to half a metre beyond where it stands. A back-up
  /// away from an obstacle the corners would sweep (turn_sweep_radius_m) is made all the same.
  bool backup_checks_tracks = false;
  double backup_track_margin_m = 0.5;
  void validate() const;
};
class Avoid {
 public:
  explicit Avoid(const AvoidOptions& o = {}) : o_(o) { o_.validate(); }
  /// Silent when the goal seeker may drive straight to the goal.
  std::optional<Proposal> propose(const Situation& s);
  /// Called when a new plan arrives (it changes what the layer does next).
  void onNewPlan(const Situation& s);
  int recoveries() const { return recoveries_total_; }
  /// A new goal: the arc, the recovery and the progress clock start afresh (the count of recoveries stays).
  void resetForNewGoal();
  bool recovering() const { return recovery_step_ > 0; }
  bool yielding() const { return yield_since_s_.has_value(); }
  int chosen() const { return chosen_; }  ///< the arc being driven (-1: none)

 private:
  /// Whether the next steps back up (`wanted`, room on the map, the strip behind seen free), by how
  /// much (at most `want_m`), and from where.
  void planBackUp(const Situation& s, double want_m, bool wanted, bool near_obstacles);
  /// The back-up's command while it is not done.
  std::optional<Proposal> backUpStep(const Situation& s, const char* reason) const;
  AvoidOptions o_;
  int chosen_ = -1;            ///< the arc being driven
  int recovery_step_ = 0;      ///< consecutive plans without a feasible arc
  int still_blocked_steps_ = 0;  ///< of them, those blocked by what stands (not Situation::blocked_by_moving)
  int recoveries_total_ = 0;
  double recovery_side_ = 1, recovery_goal_yaw_ = 0, backup_from_ = 0, backup_distance_ = 0;
  bool backing_up_ = false;
  std::optional<double> yield_since_s_;  ///< the first plan of this give-way, blocked by what moves
  /// The least left to go so far (the route's cost, or the goal distance without a route), and when.
  double best_remaining_m_ = 1e300, best_time_s_ = 0;
};

/// The subsumption arbiter with acceleration limits on its output.
struct ArbiterOptions {
  double max_accel_mps2 = 0.5;
  double max_angular_accel_radps2 = 3.0;
  void validate() const;
};
class Arbiter {
 public:
  explicit Arbiter(const ArbiterOptions& o = {}) : o_(o) { o_.validate(); }
  struct Layer {
    std::string_view name;
    std::optional<Proposal> proposal;
  };
  /// The first active layer of `by_priority` wins (stop when all are silent); its speeds are limited
  /// by the acceleration limits over dt, except a proposal that ends the mission, which stops at once.
  /// `winner` gets the winning layer's name.
  Proposal arbitrate(std::initializer_list<Layer> by_priority, double dt_s, std::string* winner = nullptr);
  /// The motors were stopped outside the arbiter (an emergency stop): ramp up from standing.
  void reset() { last_ = MotorCommand{}; }

 private:
  ArbiterOptions o_;
  MotorCommand last_;
};

/// Whether the goal lies on the map and the straight segment from the robot (level-frame origin) to
/// it crosses only Passable cells (Unknown tolerated within the camera's blind zone).
bool directPathClear(const mapping::TerrainMap& map, const Eigen::Vector2d& goal_level, double blind_zone_m);

}  // namespace stereonav::behavior
