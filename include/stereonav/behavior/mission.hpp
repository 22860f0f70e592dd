#pragma once
// §V: the mission. Every control cycle: sense (RobotIO), position (complex positioning), and every
// 20 cm pace a stereo frame is mapped, fused into the world grid and planned on (the arcs on the
// remembered window around the robot); then the behaviour layers propose and the arbiter commands.
// At the start the robot turns once in place: it calibrates the compass (hard and soft iron) and
// looks all around (active sensing) before it drives. Observers see every cycle, frame and plan;
// a MissionControl steers it from other threads.
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/behavior/behaviours.hpp"
#include "stereonav/behavior/mission_control.hpp"
#include "stereonav/behavior/mission_observer.hpp"
#include "stereonav/behavior/sensor_clock.hpp"
#include "stereonav/behavior/wheel_watch.hpp"
#include "stereonav/core/robot_io.hpp"
#include "stereonav/mapping/map_registration.hpp"
#include "stereonav/mapping/moving_tracker.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/perception/pair_sync.hpp"
#include "stereonav/planning/global_planner.hpp"
#include "stereonav/positioning/compass_calibration.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/vo/visual_odometry.hpp"

namespace stereonav::behavior {

/// Complex positioning as the mission runs it: following the corrections' trend (complex; complex_vo
/// has no trend to follow).
inline positioning::ComplexOptions missionComplexOptions() {
  positioning::ComplexOptions o;
  o.follow_trend = true;
  return o;
}

struct MissionOptions {
  perception::FramePipelineOptions perception;
  double world_grid_half_size_m = 15.0;  ///< the world grid spans this far around the start
  SurviveOptions survive;
  WheelWatchOptions wheel_watch;  ///< a stalled wheel stops the robot (wheel_watch.hpp)
  GoalOptions goal;
  AvoidOptions avoid;
  /// The route over the world grid whose cost-to-go ranks the arcs (off: the paper's nearest end).
  planning::GlobalPlannerOptions global_planner;
  ArbiterOptions arbiter;
  positioning::EstimatorKind estimator = positioning::EstimatorKind::kComplex;
  /// Complex positioning follows the corrections' trend: on a mission's mostly straight drive the
  /// plain mean's lag behind the encoders' drift (Ed) adds up to ~3 % of the distance (docs/mission.md).
  positioning::ComplexOptions complex = missionComplexOptions();
  positioning::EkfOptions ekf;
  positioning::OdometryGeometry odometry;  ///< what the robot believes of its wheels and encoders
  geometry::CameraMount mount;
  double wheel_radius_m = 0.05;
  double body_radius_m = 0.15;     ///< the cells the robot stands on are free (half its width)
  double control_dt_s = 0.1;
  double pace_m = 0.2;             ///< the paper's pace: replan every 20 cm
  double replan_period_s = 1.0;    ///< ... and at least this often when turning on the spot
  double tilt_rad = 0.5235987755982988;  ///< the head looks 30 degrees down (the ground ahead) ...
  /// ... and every `look_up_every`-th frame only this much (active sensing: at 30 degrees the view's top
  /// edge passes below the robot's own height 0.8 m ahead, so a table top at 0.45 m would be seen
  /// only when it is almost too late). 0 = never.
  double look_up_tilt_rad = 0.20943951023931953;  ///< 12 degrees
  int look_up_every = 2;
  /// With perception.require_clearance: after the calibration turn (which looks at tilt_rad all
  /// round) the head alone looks round at look_up_tilt_rad, a frame every 45 degrees of pan, so that
  /// the bands up to the body's height are seen before the robot drives.
  bool look_around = true;
  /// complex_vo: a stereo pair every this many control cycles for visual odometry (mapped only at
  /// the pace, as for the other estimators).
  int visual_every_cycles = 2;
  vo::VisualOdometryOptions visual;
  /// Each mapped frame is matched against the world grid before it is fused, and the offset found is
  /// a position fix for the estimator (beyond the paper; mapping/map_registration.hpp).
  mapping::MapRegistrationOptions map_registration;
  /// A stereo pair either of whose images spreads its grey levels less than this is blind: it is not
  /// mapped, and the survive layer stops the robot until the camera sees again (camera_health.hpp).
  /// 0 = never blind.
  double camera_min_sigma = 2.0;
  /// ... and so is one either of whose images is clipped white over more than this share of it
  /// (washed out). 1 = never.
  double camera_max_saturated_share = 0.5;
  /// A pair whose two images are not of one moment (pair_sync.hpp: the left image's patches match
  /// the right image off their rows) is treated as a blind one: neither mapped nor measured, and the
  /// robot stops when such pairs go on. Checked only when the robot or its head moved since the
  /// last pair (by pair_sync_min_move_m or pair_sync_min_turn_rad): standing, a stale image shows
  /// what a fresh one would. Off: every pair that sees is used.
  bool check_pair_sync = true;
  perception::PairSyncOptions pair_sync;
  double pair_sync_min_move_m = 0.005;
  double pair_sync_min_turn_rad = 0.0035;  ///< 0.2 degrees, of the body, the pan or the tilt
  /// Beyond the paper, for moving obstacles (people): a mapped frame that sees at least this many
  /// obstacle cells in the corridor ahead (`moving_ahead_m` long, `moving_half_width_m` to either side)
  /// where the world grid remembers free floor has seen something come into the way; the survive
  /// layer then stops the robot for `moving_wait_s` after the last such frame (it waits for the person
  /// to pass, then plans round what is left). 0 cells = never.
  int moving_min_cells = 3;
  double moving_ahead_m = 1.5;
  double moving_half_width_m = 0.45;
  double moving_wait_s = 1.0;
  /// While the robot drives ahead, the stereo pairs taken between the paces (for the visual
  /// odometry, every visual_every_cycles) are looked at too: matched and evaluated, neither fused
  /// into the world grid nor planned on. One that shows a blob of the moving tracker's (on floor
  /// seen free, not a known thing's edge: MovingTracker::blobsOf) in the corridor ahead makes the
  /// robot wait as above, and map at once. A person walking at 1 m/s crosses the corridor between
  /// two paces (0.67 s at 0.3 m/s). On by default, with what goes with it (watchForPeople();
  /// docs/planning.md).
  bool watch_between_paces = true;
  /// A watched pair's blob in the corridor counts only where the pair looked at before it (watched or
  /// paced, at most `watch_confirm_s` earlier) showed a blob within `watch_confirm_m`: a person is in
  /// both, a blob of stereo noise mostly in one. 0 m = the first sighting counts.
  double watch_confirm_m = 0.4;
  double watch_confirm_s = 0.45;
  /// ... and only where something was seen standing in it at least this high above the floor
  /// (MovingBlob::top_m), or where it has the tracker's min_near_cells of kNear cells: a blob made
  /// only of holes in the disparity (kHidden) is, in the static worlds, a box's shadow. 0 = any.
  double watch_min_top_m = 0.1;
  /// What moves, tracked over the frames and kept as an obstacle where it was last seen going
  /// (moving_tracker.hpp): a person who walked into the camera's blind zone is still there.
  mapping::MovingTrackerOptions moving_tracker;
  /// A track recalled after it ended standing (MovingTrackerOptions::recall_s), seen standing (as
  /// the watch counts it) and within this distance of the body, outside the view of the frame just
  /// mapped, is looked at before the robot drives on: it stands, pans the head there, maps one pair
  /// (a person still there is tracked again, a place seen free ends the recall) and pans back. Each
  /// recalled track once. 0 m = never (lookForStandingPeople(o, false)).
  double look_at_lost_m = 1.2;
  /// Among people (a track seen standing in the last AvoidOptions::people_about_s), a robot that has
  /// stood still for at least this long, whose new plan's arc takes the body, 0.6 m along it, out of
  /// the view of the frame just mapped (more than 0.5 rad off the head's pan), looks there first
  /// (stands, pans the head there, maps one pair, pans back) and plans afresh: a person who walked
  /// up while it stood and stopped beside the body, where the camera does not look, is seen before
  /// the body turns into them. Once per stand. 0 s = never (lookForStandingPeople(o, false)).
  double look_after_standing_s = 3.0;
  bool calibrate_compass = true;
  /// Driven from outside (a viewer): without a goal, and after reaching one, the robot waits,
  /// standing, for the next goal through the MissionControl instead of ending the mission.
  bool wait_for_goals = false;
  double declination_rad = 0.0;
  void validate() const;
};

/// The settings for a robot among people, measured together and on by default (docs/planning.md):
/// the watch between the paces (each sighting confirmed by the pair before, and only of something
/// seen standing), a blob of two cells that something nearer than the floor in view hides
/// (MovingTrackerOptions::min_near_cells), and giving way to what moves instead of turning about
/// (AvoidOptions::max_yield_s). `on = false` turns all three off (the missions before they were on by
/// default): a robot config's watch_between_paces: false and bench-nav's --no-watch-between-paces.
void watchForPeople(MissionOptions& o, bool on = true);

/// Back-ups that do not reverse into a track seen standing behind the robot, tracks that end by age
/// standing recalled for 60 s for it (AvoidOptions::backup_checks_tracks, MovingTrackerOptions::
/// recall_s). Off by default (docs/planning.md, "Backing up"); bench-nav's --backup-checks-tracks.
void checkBackUpsForTracks(MissionOptions& o, bool on = true);

/// A track last seen nearer than the floor in view stamped as the cone from it to the robot
/// (MovingTrackerOptions::near_cone), and recovery steps blocked only by what moves not counted
/// towards giving up (AvoidOptions::count_steps_blocked_by_moving off). Off by default: measured
/// together, they mend the missions they were made for but cost the hard worlds' SPL its bar
/// (docs/planning.md, "The held-out crowd worlds"); bench-nav's --near-cone.
void nearCone(MissionOptions& o, bool on = true);

/// Looking, before driving on, where a person who stood near the robot was last seen
/// (MissionOptions::look_at_lost_m = 1.2 m), tracks that end by age standing recalled for 60 s for it
/// (MovingTrackerOptions::recall_s), and, after a stand among people, where the first turn takes the
/// body (MissionOptions::look_after_standing_s). On by default (docs/planning.md, "Looking where
/// people stood");
/// `on = false`: a robot config's look_where_people_stood: false, bench-nav's --no-look-at-lost.
void lookForStandingPeople(MissionOptions& o, bool on = true);

/// Where MissionOptions::look_at_lost_m looks: a recalled track and the pan towards it.
struct LookTarget {
  int track_id = -1;
  double pan_rad = 0;  ///< towards its centre, within the head's +-170 degrees
};

/// Of the recalled tracks `lost` (world frame), the nearest to look at from `body`, whose head is
/// at `pan_rad`: seen standing (as the watch counts it: `min_top_m`, `min_near_cells`), its disc
/// within `within_m` of the wheel axis, outside the view (0.5 rad or more off the pan: the
/// frame just mapped saw what lies within it) and not among `looked_at_ids`.
std::optional<LookTarget> trackToLookAt(const std::vector<mapping::MovingTrack>& lost, const Pose2& body, double pan_rad,
                                        double within_m, double min_top_m, int min_near_cells,
                                        const std::vector<int>& looked_at_ids);

/// Where MissionOptions::look_after_standing_s looks: the bearing (level robot frame) of the point
/// `ahead_m` along `arc` (its end, if it is shorter), when that lies more than `off_pan_rad` off the
/// head's pan `pan_rad`, within the head's +-170 degrees; nothing when it lies within.
std::optional<double> turnToLookAt(const planning::Arc& arc, double pan_rad, double ahead_m, double off_pan_rad);

struct MissionResult {
  MissionStatus status = MissionStatus::kRunning;
  std::string reason;
  double time_s = 0;
  int cycles = 0, frames = 0, recoveries = 0;
  int goals_reached = 0;  ///< with wait_for_goals, every goal reached; else 1 when reached
  double estimated_distance_m = 0;
  Pose3 final_estimate;
  bool compass_calibrated = false;
  long long compass_used = 0, compass_rejected = 0;  ///< after the calibration turn
  long long visual_used = 0, visual_rejected = 0;    ///< complex_vo: the camera's heading changes
  long long slip_corrections = 0;  ///< complex_vo: camera intervals whose travel replaced the slipping wheels'
  double slip_corrected_m = 0;     ///< ... and how far they moved the position, in all
  long long map_fixes_used = 0, map_fixes_rejected = 0;  ///< positions fixed on the world grid
  int clock_resets = 0;  ///< the robot's clock jumped back by more than a cycle (sensor_clock.hpp)
  int wheel_stalls = 0;  ///< a wheel commanded to turn that did not (wheel_watch.hpp)
  int pairs_out_of_sync = 0;  ///< stereo pairs not used because their images were of two moments
  int moving_seen = 0;   ///< mapped or watched frames that saw something come into the way (MissionOptions::moving_min_cells, watch_between_paces)
  int moving_tracks = 0;  ///< things tracked as moving (MissionOptions::moving_tracker)
  int looks_at_lost = 0;  ///< looks where a person stood (MissionOptions::look_at_lost_m)
  int looks_after_standing = 0;  ///< looks where the turn after a stand went (MissionOptions::look_after_standing_s)
  std::vector<mapping::MovingTrace> moving_traces;  ///< where they were seen (of the last kMaxTraces tracks)
  double mean_cycle_ms = 0, worst_cycle_ms = 0;  ///< the stack's time per control cycle (not the simulator's)
  perception::StageTimes mean_frame;             ///< per mapped frame
  double mean_fuse_ms = 0;                       ///< registration on the world grid, fusion and window, per frame
  double mean_route_ms = 0;                      ///< the global planner's search, per frame
  planning::Route last_route;                    ///< the global planner's route from the last mapped frame
};

class Mission {
 public:
  /// Without a goal the robot waits for one through the control (after its calibration turn).
  Mission(RobotIO& io, const MissionOptions& options, const Pose2& start, const std::optional<Eigen::Vector2d>& goal_m);
  ~Mission();
  /// Observers are called in the order added; they must outlive run().
  void addObserver(MissionObserver& observer) { observers_.push_back(&observer); }
  /// Requests from `control` (which must outlive run()) are taken up every cycle; nullptr: none.
  void setControl(MissionControl* control) { control_ = control; }
  /// Runs to the end: the goal reached, a layer's stop, or a stop through the control.
  MissionResult run();
  const mapping::WorldGrid& worldGrid() const { return world_grid_; }
  /// The goal being driven to, or the last one; the start before any.
  const Eigen::Vector2d& goal() const { return goal_; }

 private:
  /// The start's turn in place; false when a stop through the control ended it.
  bool calibrationTurn(MissionResult& result);
  /// MissionOptions::look_around; false when stopped.
  bool lookAround(MissionResult& result);
  /// Stands while the head slews to (pan, tilt) (at most 4 s), a hold waiting; false when stopped.
  bool slewHead(double pan_rad, double tilt_rad, const char* layer, MissionResult& result);
  /// No encoder reading for longer than the survive layer's timeout (a board gone quiet).
  bool encodersSilent(double time_s) const { return time_s - last_encoder_time_ > o_.survive.sensor_timeout_s; }
  /// Slews there and maps one pair as the body turned by the pan; false when stopped.
  bool lookAt(double pan_rad, double tilt_rad, const char* layer, MissionResult& result);
  /// After the head looked away: the visual odometry starts afresh, the next cycle maps and plans.
  void afterLooking();
  /// Stands, looks at `pan_rad` (lookAt), slews back to `frame`'s pan and tilt, and leaves the next
  /// cycle to map and plan afresh (the looks among people); false when stopped.
  bool lookAsideAndBack(double pan_rad, const SensorFrame& frame, const char* layer, MissionResult& result);
  /// mapping::seenStanding as the watch counts it (watch_min_top_m, the tracker's min_near_cells).
  bool seenStanding(const mapping::MovingTrack& t) const;
  bool seenStanding(const mapping::MovingBlob& b) const;
  /// trackToLookAt for MissionOptions::look_at_lost_m; the track returned counts as looked at from then on.
  std::optional<LookTarget> lostToLookAt(const Pose3& pose, double pan_rad);
  /// One cycle standing (no mapping, no plan): the command, sensing, positioning, the observers.
  SensorFrame standCycle(const MotorCommand& c, bool want_stereo, const char* layer, MissionResult& result);
  /// Maps one pair and plans on it; view_yaw_rad: mapped as if the body were turned by that much (the
  /// look-around's frames, whose view lies outside the local grid ahead of the body).
  void mapFrame(const SensorFrame& frame, MissionResult& result, double view_yaw_rad = 0);
  /// A pair between the paces, looked at for something coming into the way only
  /// (MissionOptions::watch_between_paces).
  void watchFrame(const SensorFrame& frame, MissionResult& result);
  /// This frame's obstacle cells in the corridor ahead (MissionOptions::moving_ahead_m) where the world
  /// grid remembers free floor.
  int appearedCells(const mapping::TerrainMap& local, const Pose2& robot) const;
  /// Whether a point of the robot's level frame lies in that corridor, widened by `margin_m`.
  bool inCorridorAhead(const Eigen::Vector2d& level_m, double margin_m = 0) const {
    return level_m.x() > 0 && level_m.x() - margin_m <= o_.moving_ahead_m && std::abs(level_m.y()) - margin_m <= o_.moving_half_width_m;
  }
  /// Takes up the control's requests: a new goal now; returns them for the caller's stop and hold.
  MissionControl::Pending takeRequests(double time_s);
  void setGoal(const Eigen::Vector2d& goal_m, double time_s);
  void notifyCycle(double time_s, const Pose3& pose, const MotorCommand& command, std::string layer, int goals_reached,
                   double stack_ms = 0);
  void feedPositioning(const SensorFrame& frame, bool use_compass);
  void feedCamera(const SensorFrame& frame);
  /// Whether both images show something: neither flat nor washed out (camera_health.hpp).
  bool pairSees(const StereoFrame& pair) const;
  /// Whether a pair can be measured and mapped: it sees (pairSees) and, with check_pair_sync, its two
  /// images are of one moment (a pair out of sync is counted in `result`).
  enum class PairState { kUsable, kBlind, kOutOfSync };
  PairState pairState(const SensorFrame& frame, MissionResult& result);
  /// io_.advance, its stamps in the stack's monotonic time.
  SensorFrame sense(double dt_s, bool want_stereo) { return clock_.repair(io_.advance(dt_s, want_stereo), dt_s); }

  RobotIO& io_;
  SensorClock clock_;
  WheelWatch wheel_watch_;
  MissionOptions o_;
  Pose2 start_;
  Eigen::Vector2d goal_;
  std::unique_ptr<positioning::Estimator> estimator_;
  std::optional<vo::VisualOdometry> visual_;  ///< complex_vo's camera heading
  Pose2 visual_last_pose_;                    ///< the estimate at the camera's previous frame
  long long visual_frames_ = 0, visual_measured_ = 0;
  std::optional<positioning::CompassCalibration> calibration_;
  perception::FramePipeline pipeline_;
  /// The pairs between the paces (watchFrame), with buffers of its own; only with watch_between_paces.
  std::optional<perception::FramePipeline> watch_;
  /// The blobs of the last pair looked at for what moves (watched or paced), world frame, and its time.
  std::vector<Eigen::Vector2d> last_blobs_m_;
  double last_blobs_time_s_ = -1e9;
  double people_seen_s_ = -1e300;    ///< the last sighting of a track seen standing
  std::vector<int> looked_at_ids_;  ///< the recalled tracks looked at (MissionOptions::look_at_lost_m)
  /// Since when the robot stands still, and whether it looked where it turns since (look_after_standing_s).
  std::optional<double> standing_since_s_;
  bool looked_after_standing_ = false;
  void rememberBlobs(double time_s, const std::vector<mapping::MovingBlob>& blobs);
  mapping::WorldGrid world_grid_;
  mapping::MovingTracker moving_;
  mapping::TerrainMap window_;
  /// The window without the moving tracker's stamps, planned on when the plan has no feasible arc.
  mapping::TerrainMap unstamped_window_;
  planning::Plan unstamped_plan_;
  bool blocked_by_moving_ = false;
  bool have_plan_ = false, direct_clear_ = false;
  double last_plan_distance_ = -1e9, last_plan_time_ = -1e9, last_encoder_time_ = 0;
  int bumper_cycles_ = 0;  ///< cycles in a row the bumper has been pressed
  std::optional<double> camera_blind_since_s_;  ///< the first blind stereo pair of a run of them
  bool camera_out_of_sync_ = false;             ///< ... and the last of them was out of sync (not flat)
  struct PairPlace {
    Pose2 body;
    double pan_rad = 0, tilt_rad = 0;
  };
  std::optional<PairPlace> last_pair_place_;  ///< where the last stereo pair was taken from
  double moving_wait_until_s_ = -1e9;           ///< stand until then: something moved into the way ahead
  double fuse_ms_sum_ = 0, route_ms_sum_ = 0;
  planning::GlobalPlanner global_;
  planning::Route route_;                          ///< from the last mapped frame's pose
  std::optional<double> route_blocked_since_s_;    ///< the first mapped frame of a run without a route
  perception::StageTimes frame_sum_;
  Survive survive_;
  GoalSeek goal_seek_;
  Avoid avoid_;
  Arbiter arbiter_;
  MotorCommand command_;
  int frames_taken_ = 0;
  bool replan_now_ = false;     ///< a new goal or a resume: map and plan in the next cycle
  bool held_ = false;           ///< the previous cycle was held by an emergency stop
  bool has_goal_ = true;        ///< false while waiting for a goal (wait_for_goals)
  double clock_s_ = 0;          ///< the robot's time at the latest cycle
  std::vector<MissionObserver*> observers_;
  MissionControl* control_ = nullptr;
  double tiltForNextFrame() const;
};

}  // namespace stereonav::behavior
