#include "stereonav/behavior/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/perception/camera_health.hpp"

namespace stereonav::behavior {
namespace {

using WallClock = std::chrono::steady_clock;
double msSince(WallClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - t0).count();
}

bool finitePose(const Pose3& p) {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad) && std::isfinite(p.pitch_rad);
}

mapping::WorldGridOptions gridAround(const Pose2& start, double half_size, const perception::FramePipelineOptions& perception) {
  mapping::WorldGridOptions o;
  o.cell_m = perception.window.cell_m;
  o.body_bands = perception.requiredBodyBands();
  o.x_min_m = start.x_m - half_size, o.x_max_m = start.x_m + half_size;
  o.y_min_m = start.y_m - half_size, o.y_max_m = start.y_m + half_size;
  return o;
}

/// A point about a metre along the route, which way a recovery turns (nullopt without a route).
std::optional<Eigen::Vector2d> routeAhead(const planning::Route& r) {
  constexpr std::size_t kAheadCells = 10;
  if (!r.reachable || r.points_m.empty()) return std::nullopt;
  return r.points_m[std::min(kAheadCells, r.points_m.size() - 1)];
}

/// complex_vo keeps its heading through the calibration turn when the camera placed this share of
/// the turn's frames (the rest are carried by the encoders).
constexpr double kCameraFollowedShare = 0.9;

/// How far along the chosen arc MissionOptions::look_after_standing_s looks: where the body turns in
/// its first seconds (a 0.3 m radius has turned 2 rad there, and its point lies 1 rad off ahead).
constexpr double kTurnLookAheadM = 0.6;
/// Half the camera's view (33 degrees) less a margin: what the frame just mapped saw.
constexpr double kInViewRad = 0.5;
/// The head turns at most 170 degrees either way.
constexpr double kMaxPanRad = 2.9670597283903604;

}  // namespace

void watchForPeople(MissionOptions& o, bool on) {
  o.watch_between_paces = on;
  // On: the options' own defaults, which are these settings; off: the missions before them.
  o.moving_tracker.min_near_cells = on ? mapping::MovingTrackerOptions{}.min_near_cells : 0;
  o.avoid.max_yield_s = on ? AvoidOptions{}.max_yield_s : 0.0;
}

namespace {
/// Tracks that end by age standing are recalled for as long as a back-up or a look needs them.
void recallWhereNeeded(MissionOptions& o) {
  o.moving_tracker.recall_s =
      o.avoid.backup_checks_tracks || o.look_at_lost_m > 0 ? mapping::MovingTrackerOptions{}.recall_s : 0.0;
}
}  // namespace

void nearCone(MissionOptions& o, bool on) {
  o.moving_tracker.near_cone = on;
  o.avoid.count_steps_blocked_by_moving = !on;
}

void checkBackUpsForTracks(MissionOptions& o, bool on) {
  o.avoid.backup_checks_tracks = on;
  recallWhereNeeded(o);
}

void lookForStandingPeople(MissionOptions& o, bool on) {
  o.look_at_lost_m = on ? MissionOptions{}.look_at_lost_m : 0.0;
  o.look_after_standing_s = on ? MissionOptions{}.look_after_standing_s : 0.0;
  recallWhereNeeded(o);
}

void MissionOptions::validate() const {
  perception.validate();
  survive.validate();
  wheel_watch.validate();
  goal.validate();
  avoid.validate();
  arbiter.validate();
  odometry.validate();
  complex.validate();
  ekf.validate();
  mount.validate();
  global_planner.validate();
  requireThat(world_grid_half_size_m > 1 && world_grid_half_size_m <= 500, "mission.world_grid_half_size_m",
              world_grid_half_size_m, "in (1, 500] m");
  requireThat(control_dt_s > 0 && control_dt_s <= 1, "mission.control_dt_s", control_dt_s, "in (0, 1] s");
  requireThat(body_radius_m >= 0 && body_radius_m < 2, "mission.body_radius_m", body_radius_m, "in [0, 2) m");
  requireThat(pace_m > 0 && pace_m <= 3, "mission.pace_m", pace_m, "in (0, 3] m");
  requireThat(replan_period_s > 0, "mission.replan_period_s", replan_period_s, "> 0");
  requireThat(std::abs(tilt_rad) < 1.4, "mission.tilt_rad", tilt_rad, "within +-80 degrees");
  requireThat(std::abs(look_up_tilt_rad) < 1.4, "mission.look_up_tilt_rad", look_up_tilt_rad, "within +-80 degrees");
  requireThat(look_up_every >= 0, "mission.look_up_every", look_up_every, ">= 0 (0 = never)");
  requireThat(visual_every_cycles >= 1, "mission.visual_every_cycles", visual_every_cycles, ">= 1");
  requireThat(camera_min_sigma >= 0 && camera_min_sigma < 128, "mission.camera_min_sigma", camera_min_sigma,
              "in [0, 128) grey levels");
  requireThat(camera_max_saturated_share > 0 && camera_max_saturated_share <= 1, "mission.camera_max_saturated_share",
              camera_max_saturated_share, "in (0, 1] (1 = never)");
  pair_sync.validate();
  requireThat(pair_sync_min_move_m >= 0, "mission.pair_sync_min_move_m", pair_sync_min_move_m, ">= 0");
  requireThat(pair_sync_min_turn_rad >= 0, "mission.pair_sync_min_turn_rad", pair_sync_min_turn_rad, ">= 0");
  requireThat(moving_min_cells >= 0, "mission.moving_min_cells", moving_min_cells, ">= 0 (0 = never)");
  requireThat(moving_ahead_m > 0 && moving_ahead_m <= 5, "mission.moving_ahead_m", moving_ahead_m, "in (0, 5] m");
  requireThat(moving_half_width_m > 0 && moving_half_width_m <= 2, "mission.moving_half_width_m", moving_half_width_m, "in (0, 2] m");
  requireThat(watch_confirm_m >= 0 && watch_confirm_m <= 5, "mission.watch_confirm_m", watch_confirm_m, "in [0, 5] m");
  requireThat(watch_confirm_s >= 0 && watch_confirm_s <= 5, "mission.watch_confirm_s", watch_confirm_s, "in [0, 5] s");
  requireThat(watch_min_top_m >= 0 && watch_min_top_m <= 2, "mission.watch_min_top_m", watch_min_top_m, "in [0, 2] m");
  requireThat(moving_wait_s >= 0 && moving_wait_s <= 30, "mission.moving_wait_s", moving_wait_s, "in [0, 30] s");
  requireThat(look_at_lost_m >= 0 && look_at_lost_m <= 5, "mission.look_at_lost_m", look_at_lost_m, "in [0, 5] m (0 = never)");
  requireThat(look_after_standing_s >= 0 && look_after_standing_s <= 600, "mission.look_after_standing_s", look_after_standing_s,
              "in [0, 600] s (0 = never)");
  visual.validate();
  map_registration.validate();
  moving_tracker.validate();
}

Mission::Mission(RobotIO& io, const MissionOptions& options, const Pose2& start, const std::optional<Eigen::Vector2d>& goal)
    : io_(io),
      wheel_watch_(options.wheel_watch, options.odometry),
      o_((options.validate(), options)),
      start_(start),
      goal_(goal.value_or(Eigen::Vector2d(start.x_m, start.y_m))),
      pipeline_(options.perception),
      world_grid_(gridAround(start, options.world_grid_half_size_m, options.perception)),
      moving_(options.moving_tracker),
      global_(options.global_planner),
      survive_(options.survive),
      goal_seek_(options.goal),
      avoid_(options.avoid),
      arbiter_(options.arbiter) {
  requireThat(goal_.allFinite(), "goal", fmt::format("({}, {})", goal_.x(), goal_.y()), "finite");
  has_goal_ = goal.has_value();
  requireThat(has_goal_ || o_.wait_for_goals, "goal", "none", "given (or mission.wait_for_goals on)");
  estimator_ = positioning::makeEstimator(o_.estimator, o_.odometry, start_, o_.complex, o_.ekf);
  if (positioning::usesCamera(o_.estimator)) visual_.emplace(o_.visual);
  if (o_.watch_between_paces) watch_.emplace(o_.perception);
  command_.tilt_target_rad = o_.tilt_rad;
}

Mission::~Mission() = default;

void Mission::feedPositioning(const SensorFrame& frame, bool use_compass) {
  // The reading's own time: a silent board repeats its last reading while the cycles go on.
  if (estimator_->updateEncoders(frame.encoders) == positioning::ReadingStatus::kUsed) {
    last_encoder_time_ = frame.encoders.time_s;
  }
  if (use_compass && frame.compass) {
    estimator_->updateCompass(calibration_ ? calibration_->apply(*frame.compass) : *frame.compass);
  }
}

bool Mission::pairSees(const StereoFrame& pair) const {
  const auto sees = [this](const ImageU8& image) {
    return perception::imageSeesSomething(image, o_.camera_min_sigma, o_.camera_max_saturated_share);
  };
  return sees(pair.left) && sees(pair.right);
}

Mission::PairState Mission::pairState(const SensorFrame& frame, MissionResult& result) {
  const StereoFrame& pair = *frame.stereo;
  const PairPlace here{estimator_->pose().planar(), frame.pan_rad, frame.tilt_rad};
  const bool moved = !last_pair_place_ ||
                     std::hypot(here.body.x_m - last_pair_place_->body.x_m, here.body.y_m - last_pair_place_->body.y_m) >
                         o_.pair_sync_min_move_m ||
                     std::abs(angleDifference(here.body.yaw_rad, last_pair_place_->body.yaw_rad)) > o_.pair_sync_min_turn_rad ||
                     std::abs(here.pan_rad - last_pair_place_->pan_rad) > o_.pair_sync_min_turn_rad ||
                     std::abs(here.tilt_rad - last_pair_place_->tilt_rad) > o_.pair_sync_min_turn_rad;
  last_pair_place_ = here;
  if (!pairSees(pair)) return PairState::kBlind;
  if (!o_.check_pair_sync || !moved || !perception::checkPairSync(pair.left, pair.right, o_.pair_sync).out_of_sync) {
    return PairState::kUsable;
  }
  ++result.pairs_out_of_sync;
  return PairState::kOutOfSync;
}

void Mission::feedCamera(const SensorFrame& frame) {
  if (!visual_ || !frame.stereo) return;
  // The estimate's motion since the camera's previous frame seeds the tracker.
  const Pose2 now = estimator_->pose().planar();
  const bool first = visual_frames_ == 0;
  const vo::VisualOdometryResult r =
      visual_->process(*frame.stereo, geometry::cameraToRobot(o_.mount, frame.pan_rad, frame.tilt_rad),
                       relativePose(visual_last_pose_, now));
  visual_last_pose_ = now;
  ++visual_frames_;
  if (r.measured && estimator_->updateVisual(r.reading) == positioning::ReadingStatus::kUsed) ++visual_measured_;
  else if (first) ++visual_measured_;  // the first frame has nothing to be measured against
}

int Mission::appearedCells(const mapping::TerrainMap& local, const Pose2& robot) const {
  const PlanarFrame frame(robot);
  int appeared = 0;
  for (int cell = 0; cell < local.geometry.size(); ++cell) {
    if (local.cls[cell] != mapping::CellClass::kObstacle) continue;
    const Eigen::Vector2d c = local.geometry.centre(cell);
    if (!inCorridorAhead(c)) continue;
    const Eigen::Vector2d w = frame.toWorld(c);
    // Floor seen free in several frames (not just once, nor an edge of what was seen): a person
    // walks where the robot has looked; a wall first matched where its foot was guessed free does not count.
    appeared += world_grid_.logOddsAt(w.x(), w.y()) <= mapping::kSeenFreeLogOdds;
  }
  return appeared;
}

void Mission::mapFrame(const SensorFrame& frame, MissionResult& result, double view_yaw_rad) {
  const StereoFrame& stereo = *frame.stereo;
  // The local grid lies ahead of the body; a frame mapped with view_yaw_rad is mapped as if the body
  // were turned by that much about its centre (the camera's place and view turned back by it).
  const auto view_pose = [&] {
    Pose3 p = estimator_->pose();
    p.yaw_rad = wrapAngle(p.yaw_rad + view_yaw_rad);
    return p;
  };
  Pose3 pose = view_pose();
  mapping::FrameTransform level =
      mapping::cameraToLevel(o_.mount, frame.pan_rad, frame.tilt_rad, pose.pitch_rad, pose.roll_rad, o_.wheel_radius_m);
  if (view_yaw_rad != 0) {
    const Eigen::Isometry3d turn(Eigen::AngleAxisd(-view_yaw_rad, Eigen::Vector3d::UnitZ()));
    level.camera_to_level = turn * level.camera_to_level;
    level.camera_level_m = turn * level.camera_level_m;
  }
  pipeline_.process(stereo.left, stereo.right, stereo.geometry, level, PlanarFrame(pose.planar()).toLocal(goal_));
  const auto t0 = WallClock::now();
  if (o_.map_registration.enabled) {
    // Where the map, as it was before this frame, puts the robot: a position fix (map_registration.hpp).
    const mapping::MapRegistration fix =
        mapping::registerToMap(world_grid_, pipeline_.terrain(), pose.planar(), o_.map_registration);
    if (fix.found) {
      estimator_->updatePosition(positioning::PositionReading{
          frame.time_s, Eigen::Vector2d(pose.x_m, pose.y_m) + fix.offset_m, fix.covariance_m2});
      pose = view_pose();
    }
  }
  const Eigen::Vector2d goal_level = PlanarFrame(pose.planar()).toLocal(goal_);
  if (o_.moving_min_cells > 0 && appearedCells(pipeline_.terrain(), pose.planar()) >= o_.moving_min_cells) {
    moving_wait_until_s_ = frame.time_s + o_.moving_wait_s;
    ++result.moving_seen;
  }
  rememberBlobs(frame.time_s, moving_.update(frame.time_s, pipeline_.terrain(), pose.planar(), world_grid_));
  for (const mapping::MovingTrack& t : moving_.tracks())
    if (seenStanding(t)) people_seen_s_ = std::max(people_seen_s_, t.last_seen_s);
  world_grid_.integrate(pipeline_.terrain(), pose.planar(), level.camera_level_m);
  world_grid_.markFootprintFree(pose.planar(), o_.body_radius_m);
  // Plan on the remembered window around the robot: what left the view is still there, and so is
  // what moved where the camera cannot see it.
  const double keep_clear_m = o_.body_radius_m + (o_.perception.obstacles.mask_cells / 2) * world_grid_.options().cell_m;
  const auto stamp_moving = [&](mapping::TerrainMap& w) { moving_.stampInto(frame.time_s, pose.planar(), keep_clear_m, w); };
  mapping::plannableWindow(world_grid_, pose.planar(), pipeline_.terrain().geometry, level, o_.perception.obstacles,
                           o_.body_radius_m, window_, stamp_moving);
  const double fuse_ms = msSince(t0);
  const PlanarFrame robot_frame(pose.planar());
  planning::EndCost end_cost;
  double route_ms = 0;
  if (o_.global_planner.enabled) {
    const auto t1 = WallClock::now();
    const Eigen::Vector2d here(pose.x_m, pose.y_m);
    global_.plan(world_grid_, goal_, here);
    route_ = global_.routeFrom(here);
    route_ms = msSince(t1);
    end_cost = [&](const Eigen::Vector2d& end_level) { return global_.costAt(robot_frame.toWorld(end_level)); };
    if (route_.reachable) route_blocked_since_s_.reset();
    else if (!route_blocked_since_s_) route_blocked_since_s_ = frame.time_s;
  }
  pipeline_.planOn(window_, goal_level, end_cost);
  // No feasible arc: would there be one without what the tracker keeps? Then a person is in the way
  // (or stopped for the robot), and the robot gives way and waits instead of turning about.
  blocked_by_moving_ = false;
  if (pipeline_.plan().status != planning::PlanStatus::kOk && !moving_.tracks().empty() && o_.avoid.max_yield_s > 0) {
    mapping::plannableWindow(world_grid_, pose.planar(), pipeline_.terrain().geometry, level, o_.perception.obstacles,
                             o_.body_radius_m, unstamped_window_, {});
    pipeline_.planner().plan(unstamped_window_, goal_level, unstamped_plan_, end_cost);
    blocked_by_moving_ = unstamped_plan_.status == planning::PlanStatus::kOk;
  }
  direct_clear_ = directPathClear(window_, goal_level, o_.perception.planner.blind_zone_m);
  have_plan_ = true;
  ++result.frames;
  ++frames_taken_;
  fuse_ms_sum_ += fuse_ms;
  route_ms_sum_ += route_ms;
  const perception::StageTimes& t = pipeline_.times();
  frame_sum_ += t;
  if (control_ && control_->pixelGoals()) {
    auto view = std::make_shared<PixelGoalView>();
    view->time_s = frame.time_s;
    view->disparity = pipeline_.disparity();
    view->geometry = stereo.geometry;
    view->level = level;
    view->robot = pose;
    view->wheel_radius_m = o_.wheel_radius_m;
    control_->publish(std::move(view));
  }
  const FrameRecord record{frame.time_s, &stereo.left, &pipeline_.disparity(), &window_, &pipeline_.plan(),
                           &pipeline_.planner(), goal_level, pose, t, fuse_ms, &world_grid_, route_ms};
  const PlanRecord plan{frame.time_s, pose, goal_level, &pipeline_.plan(), &pipeline_.planner(), direct_clear_};
  for (MissionObserver* o : observers_) o->onFrame(record);
  for (MissionObserver* o : observers_) o->onPlan(plan);
}

bool Mission::seenStanding(const mapping::MovingTrack& t) const {
  return mapping::seenStanding(t, o_.watch_min_top_m, o_.moving_tracker.min_near_cells);
}

bool Mission::seenStanding(const mapping::MovingBlob& b) const {
  return mapping::seenStanding(b, o_.watch_min_top_m, o_.moving_tracker.min_near_cells);
}

void Mission::rememberBlobs(double time_s, const std::vector<mapping::MovingBlob>& blobs) {
  last_blobs_m_.clear();
  for (const mapping::MovingBlob& b : blobs) last_blobs_m_.push_back(b.centre_m);
  last_blobs_time_s_ = time_s;
}

void Mission::watchFrame(const SensorFrame& frame, MissionResult& result) {
  const StereoFrame& stereo = *frame.stereo;
  const Pose3 pose = estimator_->pose();
  const mapping::FrameTransform level =
      mapping::cameraToLevel(o_.mount, frame.pan_rad, frame.tilt_rad, pose.pitch_rad, pose.roll_rad, o_.wheel_radius_m);
  watch_->process(stereo.left, stereo.right, stereo.geometry, level, PlanarFrame(pose.planar()).toLocal(goal_));
  const PlanarFrame body(pose.planar());
  const std::vector<mapping::MovingBlob>& blobs = moving_.blobsOf(watch_->terrain(), pose.planar(), world_grid_);
  const bool recent = frame.time_s - last_blobs_time_s_ <= o_.watch_confirm_s;
  const auto confirmed = [&](const mapping::MovingBlob& b) {
    return o_.watch_confirm_m <= 0 || (recent && std::any_of(last_blobs_m_.begin(), last_blobs_m_.end(), [&](const Eigen::Vector2d& c) {
                                         return (c - b.centre_m).norm() <= o_.watch_confirm_m;
                                       }));
  };
  const bool seen = std::any_of(blobs.begin(), blobs.end(), [&](const mapping::MovingBlob& b) {
    return inCorridorAhead(body.toLocal(b.centre_m), b.extent_m) && confirmed(b) &&
           seenStanding(b);
  });
  rememberBlobs(frame.time_s, blobs);
  if (!seen) return;
  moving_wait_until_s_ = frame.time_s + o_.moving_wait_s;
  replan_now_ = true;  // the next cycle maps it: the tracker and the world grid see it too
  ++result.moving_seen;
}

MissionControl::Pending Mission::takeRequests(double time_s) {
  if (!control_) return {};
  MissionControl::Pending p = control_->take();
  if (p.goal_m) setGoal(*p.goal_m, time_s);
  return p;
}

void Mission::setGoal(const Eigen::Vector2d& goal_m, double time_s) {
  goal_ = goal_m;
  has_goal_ = true;
  goal_seek_.reset();
  avoid_.resetForNewGoal();
  route_blocked_since_s_.reset();
  replan_now_ = true;
  for (MissionObserver* o : observers_) o->onGoal(GoalRecord{time_s, goal_});
}

void Mission::notifyCycle(double time_s, const Pose3& pose, const MotorCommand& command, std::string layer,
                          int goals_reached, double stack_ms) {
  if (observers_.empty()) return;
  const CycleRecord record{time_s, pose, command, std::move(layer), goal_, has_goal_, goals_reached, estimator_->stats(),
                           stack_ms};
  for (MissionObserver* o : observers_) o->onCycle(record);
}

bool Mission::calibrationTurn(MissionResult& result) {
  // One turn in place at a gentle rate; the compass's field traces the ellipse the calibration fits,
  // and the head looks all around every 45 degrees.
  const double omega = 0.6, dt = o_.control_dt_s;
  const int steps = static_cast<int>(std::ceil(2.0 * std::numbers::pi / omega / dt)) + 2;
  std::vector<CompassReading> turn;
  MotorCommand c;
  c.omega_radps = omega;
  c.tilt_target_rad = o_.tilt_rad;
  const int frame_every = std::max(1, static_cast<int>(std::lround(0.785 / omega / dt)));
  // A command every cycle, as on every other path: a real board's watchdog stops a robot whose host
  // falls silent (docs/protocol.md).
  for (int i = 0; i < steps;) {
    const MissionControl::Pending request = takeRequests(clock_s_);
    if (request.stop) return false;
    if (request.hold) {  // the turn waits, standing, and goes on where it was after a resume
      standCycle(MotorCommand{.tilt_target_rad = o_.tilt_rad}, false, "hold", result);
      continue;
    }
    io_.command(c);
    const bool want_map = i % frame_every == 0;
    const SensorFrame f = sense(dt, want_map || (visual_ && i % o_.visual_every_cycles == 0));
    feedPositioning(f, false);
    // Encoders silent (a board gone quiet; the survive layer's measure): the turn ends uncalibrated
    // and the survive layer ends the mission in its first cycle.
    if (f.time_s - last_encoder_time_ > o_.survive.sensor_timeout_s) {
      result.time_s = clock_s_ = f.time_s;
      return true;
    }
    // A blind pair, or one out of sync, is neither measured nor mapped.
    const bool sees = f.stereo && pairState(f, result) == PairState::kUsable;
    if (sees) feedCamera(f);
    if (f.compass) turn.push_back(*f.compass);
    if (sees && want_map) mapFrame(f, result);
    result.time_s = clock_s_ = f.time_s;
    ++result.cycles;
    notifyCycle(f.time_s, estimator_->pose(), c, "calibrate", 0);
    ++i;
  }
  c.omega_radps = 0;
  std::vector<CompassReading> still;
  for (int i = 0; i < 10; ++i) {
    io_.command(c);
    const SensorFrame f = sense(dt, false);
    feedPositioning(f, false);
    if (f.compass && i >= 5) still.push_back(*f.compass);
    ++result.cycles;
  }
  calibration_ = positioning::fitCompassCalibration(turn, o_.declination_rad);
  result.compass_calibrated = calibration_.has_value();
  // Start positioning afresh from here: the encoders' position, the calibrated compass's heading
  // (circular mean of half a second standing still), which the encoders' turn has drifted from.
  // complex_vo keeps its own heading when the camera followed the turn: the start's, turned by what
  // the camera measured, which is better than a compass that iron near the start may bend by 10
  // degrees and more (a calibration at one place cannot tell a nearby cabinet's field from the earth's).
  Pose2 here = estimator_->pose().planar();
  const bool camera_followed = visual_ && visual_frames_ > 0 &&
                               static_cast<double>(visual_measured_) >= kCameraFollowedShare * static_cast<double>(visual_frames_);
  const bool from_compass = calibration_ && !still.empty() && !camera_followed;
  if (from_compass) {
    double sx = 0, sy = 0;
    for (const auto& r : still) {
      const CompassReading a = calibration_->apply(r);
      sx += std::cos(a.yaw_rad), sy += std::sin(a.yaw_rad);
    }
    here.yaw_rad = std::atan2(sy, sx);
  }
  io_.command(c);
  const EncoderReading last = sense(dt, false).encoders;
  // A start heading taken from the compass weighs as one reading, not as a known one.
  positioning::ComplexOptions complex = o_.complex;
  if (!camera_followed) complex.visual_prior_distance_m = complex.prior_distance_m;
  positioning::EkfOptions ekf = o_.ekf;
  if (from_compass) ekf.initial_heading_sigma_rad = std::max(ekf.initial_heading_sigma_rad, ekf.compass_sigma_rad);
  estimator_ = positioning::makeEstimator(o_.estimator, o_.odometry, here, complex, ekf);
  estimator_->updateEncoders(last);
  if (visual_) visual_->reset();
  visual_frames_ = visual_measured_ = 0;
  last_encoder_time_ = last.time_s;
  return true;
}

SensorFrame Mission::standCycle(const MotorCommand& c, bool want_stereo, const char* layer, MissionResult& result) {
  io_.command(c);
  const SensorFrame f = sense(o_.control_dt_s, want_stereo);
  feedPositioning(f, false);
  result.time_s = clock_s_ = f.time_s;
  ++result.cycles;
  notifyCycle(f.time_s, estimator_->pose(), c, layer, 0);
  return f;
}

bool Mission::slewHead(double pan_rad, double tilt_rad, const char* layer, MissionResult& result) {
  const MotorCommand c{.pan_target_rad = pan_rad, .tilt_target_rad = tilt_rad};
  for (int i = 0; i < 40;) {
    const MissionControl::Pending request = takeRequests(clock_s_);
    if (request.stop) return false;
    if (request.hold) {
      standCycle(MotorCommand{.tilt_target_rad = o_.tilt_rad}, false, "hold", result);
      continue;
    }
    const SensorFrame f = standCycle(c, false, layer, result);
    ++i;
    // Encoders silent (a board gone quiet): no more standing here; the survive layer ends the
    // mission in the next cycle that drives.
    if (encodersSilent(f.time_s)) break;
    if (std::abs(f.pan_rad - pan_rad) < 0.01 && std::abs(f.tilt_rad - tilt_rad) < 0.01) break;
  }
  return true;
}

bool Mission::lookAt(double pan_rad, double tilt_rad, const char* layer, MissionResult& result) {
  if (!slewHead(pan_rad, tilt_rad, layer, result)) return false;
  const SensorFrame f = standCycle(MotorCommand{.pan_target_rad = pan_rad, .tilt_target_rad = tilt_rad}, true, layer, result);
  if (f.stereo && pairState(f, result) == PairState::kUsable) mapFrame(f, result, f.pan_rad);
  return true;
}

bool Mission::lookAround(MissionResult& result) {
  constexpr double kPansDeg[] = {0, 45, 90, 135, 170, -45, -90, -135, -170};
  for (const double pan_deg : kPansDeg)
    if (!lookAt(degToRad(pan_deg), o_.look_up_tilt_rad, "look around", result)) return false;
  afterLooking();
  return true;
}

bool Mission::lookAsideAndBack(double pan_rad, const SensorFrame& frame, const char* layer, MissionResult& result) {
  // Stand, look there and back; the next cycle maps and plans afresh, looking ahead.
  if (!lookAt(pan_rad, o_.tilt_rad, layer, result) || !slewHead(frame.pan_rad, frame.tilt_rad, layer, result)) return false;
  afterLooking();
  command_ = MotorCommand{.pan_target_rad = frame.pan_rad, .tilt_target_rad = frame.tilt_rad};
  arbiter_.reset();
  return true;
}

void Mission::afterLooking() {
  // The visual odometry measures from the next pair on (the head moved, the body did not), and the
  // first cycle that drives maps and plans afresh, looking ahead.
  if (visual_) visual_->reset();
  have_plan_ = false;
}

std::optional<LookTarget> trackToLookAt(const std::vector<mapping::MovingTrack>& lost, const Pose2& body, double pan_rad,
                                        double within_m, double min_top_m, int min_near_cells,
                                        const std::vector<int>& looked_at_ids) {
  const PlanarFrame frame(body);
  std::optional<LookTarget> target;
  double nearest_m = within_m;
  for (const mapping::MovingTrack& t : lost) {
    if (!mapping::seenStanding(t, min_top_m, min_near_cells)) continue;
    if (std::find(looked_at_ids.begin(), looked_at_ids.end(), t.id) != looked_at_ids.end()) continue;
    const Eigen::Vector2d at = frame.toLocal(t.position_m);
    const double gap_m = at.norm() - t.radius_m, bearing = std::atan2(at.y(), at.x());
    if (gap_m >= nearest_m || std::abs(angleDifference(bearing, pan_rad)) < kInViewRad) continue;
    nearest_m = gap_m;
    target = LookTarget{t.id, std::clamp(bearing, -kMaxPanRad, kMaxPanRad)};
  }
  return target;
}

std::optional<double> turnToLookAt(const planning::Arc& arc, double pan_rad, double ahead_m, double off_pan_rad) {
  const Pose2 at = arc.poseAt(std::min(ahead_m, arc.length_m));
  const double bearing = std::atan2(at.y_m, at.x_m);
  if (std::abs(angleDifference(bearing, pan_rad)) <= off_pan_rad) return std::nullopt;
  return std::clamp(bearing, -kMaxPanRad, kMaxPanRad);
}

std::optional<LookTarget> Mission::lostToLookAt(const Pose3& pose, double pan_rad) {
  std::erase_if(looked_at_ids_, [&](int id) {
    return std::none_of(moving_.lost().begin(), moving_.lost().end(), [&](const mapping::MovingTrack& t) { return t.id == id; });
  });
  const std::optional<LookTarget> target = trackToLookAt(moving_.lost(), pose.planar(), pan_rad, o_.look_at_lost_m, o_.watch_min_top_m,
                                                         o_.moving_tracker.min_near_cells, looked_at_ids_);
  if (target) looked_at_ids_.push_back(target->track_id);
  return target;
}

double Mission::tiltForNextFrame() const {
  return o_.look_up_every > 0 && (frames_taken_ + 1) % o_.look_up_every == 0 ? o_.look_up_tilt_rad : o_.tilt_rad;
}

MissionResult Mission::run() {
  MissionResult result;
  if (has_goal_)
    for (MissionObserver* o : observers_) o->onGoal(GoalRecord{0.0, goal_});
  // One still cycle first: the encoders' first reading is their counters' zero (dead reckoning counts
  // from it), so the robot must not move before it; a turn started at once would go uncounted.
  io_.command(MotorCommand{.tilt_target_rad = o_.tilt_rad});
  feedPositioning(sense(o_.control_dt_s, false), false);
  ++result.cycles;
  bool turned = !o_.calibrate_compass || calibrationTurn(result);
  if (turned && o_.look_around && o_.perception.require_clearance) turned = lookAround(result);
  double cycle_ms_sum = 0;
  int driving_cycles = 0;
  while (turned) {
    const MissionControl::Pending request = takeRequests(clock_s_);
    if (request.stop) break;
    if (held_ && !request.hold) replan_now_ = true;  // resumed: replan before driving again
    held_ = request.hold;
    const Pose3 before = estimator_->pose();
    const double travelled = result.estimated_distance_m;
    const bool want_map = !have_plan_ || replan_now_ || travelled - last_plan_distance_ >= o_.pace_m ||
                          result.time_s - last_plan_time_ >= o_.replan_period_s;
    const bool want_visual = visual_ && result.cycles % o_.visual_every_cycles == 0;
    const SensorFrame frame = sense(o_.control_dt_s, want_map || want_visual);
    const auto t0 = WallClock::now();
    feedPositioning(frame, true);
    wheel_watch_.update(frame.encoders, command_);  // command_: the one applied over this interval
    const bool stalled = wheel_watch_.holding(frame.time_s);
    if (frame.stereo) {
      const PairState state = pairState(frame, result);
      const bool blind = state != PairState::kUsable;
      camera_out_of_sync_ = state == PairState::kOutOfSync;
      if (!blind) camera_blind_since_s_.reset();
      else if (!camera_blind_since_s_) camera_blind_since_s_ = frame.time_s;
      // A blind pair is no measurement for the visual odometry either: the next pair that sees is
      // measured against the last one that did.
      if (!blind) feedCamera(frame);
    }
    const Pose3 pose = estimator_->pose();
    if (finitePose(pose) && finitePose(before)) result.estimated_distance_m += std::hypot(pose.x_m - before.x_m, pose.y_m - before.y_m);
    result.time_s = clock_s_ = frame.time_s;
    // A blind pair is not mapped (it shows nothing, not free space); the next cycle asks for a pair
    // again, to see when the camera is back.
    const bool mapped = frame.stereo && want_map && finitePose(pose) && !camera_blind_since_s_;
    if (camera_blind_since_s_ || stalled) replan_now_ = true;
    if (mapped) {
      replan_now_ = false;
      mapFrame(frame, result);
      last_plan_distance_ = result.estimated_distance_m;
      last_plan_time_ = frame.time_s;
    } else if (frame.stereo && have_plan_ && command_.v_mps > 0 && watch_ && o_.moving_min_cells > 0 &&
               finitePose(pose) && !camera_blind_since_s_) {
      // Only while driving ahead: standing, the paced frames see what comes (watching then kept the
      // robot standing as long as a person walked a loop before it).
      watchFrame(frame, result);
    }
    // The look does not stand the robot while its encoders are silent: the survive layer ends the mission.
    if (mapped && o_.look_at_lost_m > 0 && has_goal_ && !request.hold && !encodersSilent(frame.time_s)) {
      if (const std::optional<LookTarget> look = lostToLookAt(pose, frame.pan_rad)) {
        ++result.looks_at_lost;
        if (!lookAsideAndBack(look->pan_rad, frame, "look where a person stood", result)) break;
        continue;
      }
    }
    Situation s;
    s.time_s = frame.time_s;
    s.pose = pose;
    s.distance_m = result.estimated_distance_m;
    s.goal_m = goal_;
    s.bumper = frame.bumper;
    bumper_cycles_ = frame.bumper ? bumper_cycles_ + 1 : 0;
    s.bumper_cycles = bumper_cycles_;
    s.seconds_since_encoders = frame.time_s - last_encoder_time_;
    s.pose_valid = finitePose(pose);
    s.camera_blind = camera_blind_since_s_.has_value();
    s.seconds_camera_blind = camera_blind_since_s_ ? frame.time_s - *camera_blind_since_s_ : 0.0;
    s.camera_out_of_sync = s.camera_blind && camera_out_of_sync_;
    s.wheel_stalled = stalled;
    s.moving_ahead = frame.time_s < moving_wait_until_s_;
    s.blocked_by_moving = blocked_by_moving_;
    if (o_.avoid.backup_checks_tracks) {
      // What was seen standing (as the watch counts it; a track of holes in the disparity alone is,
      // in the static worlds, a box's shadow), for the back-ups.
      const PlanarFrame body(pose.planar());
      for (const mapping::MovingTrack& t : moving_.tracks()) {
        if (!seenStanding(t)) continue;
        const Eigen::Vector2d now = t.predicted(frame.time_s - t.last_seen_s, o_.moving_tracker.horizon_s);
        s.tracks.push_back(TrackedDisc{body.toLocal(now), t.radius_m});
      }
      for (const mapping::MovingTrack& t : moving_.lost())
        if (seenStanding(t)) s.tracks.push_back(TrackedDisc{body.toLocal(t.position_m), t.radius_m});
    }
    s.wheel_given_up = wheel_watch_.givenUp(frame.time_s);
    if (have_plan_) {
      s.plan = &pipeline_.plan();
      s.planner = &pipeline_.planner();
      s.map = &window_;
      s.direct_path_clear = direct_clear_;
      if (o_.global_planner.enabled) {
        s.route_cost_m = route_.cost_m;
        s.route_ahead_m = routeAhead(route_);
        s.seconds_route_blocked = route_blocked_since_s_ ? frame.time_s - *route_blocked_since_s_ : 0.0;
        s.seconds_since_people = frame.time_s - people_seen_s_;
      }
      if (mapped && !request.hold && has_goal_) avoid_.onNewPlan(s);  // held or waiting, the avoid layer does not drive
    }
    if (mapped && have_plan_ && has_goal_ && !request.hold && o_.look_after_standing_s > 0 && !looked_after_standing_ &&
        standing_since_s_ && frame.time_s - *standing_since_s_ >= o_.look_after_standing_s && !direct_clear_ &&
        frame.time_s - people_seen_s_ <= o_.avoid.people_about_s && !encodersSilent(frame.time_s)) {
      const int chosen = avoid_.chosen();
      const auto& arcs = pipeline_.planner().arcs();
      const std::optional<double> pan = chosen >= 0 && chosen < static_cast<int>(arcs.size())
                                            ? turnToLookAt(arcs[static_cast<std::size_t>(chosen)], frame.pan_rad, kTurnLookAheadM, kInViewRad)
                                            : std::nullopt;
      if (pan) {
        looked_after_standing_ = true;
        ++result.looks_after_standing;
        if (!lookAsideAndBack(*pan, frame, "look where the turn goes", result)) break;
        continue;
      }
    }
    std::string layer;
    const std::optional<Proposal> survive = survive_.propose(s);
    Proposal p;
    // Standing, at once and without the arbiter's ramp (which then restarts from standing).
    const auto standStill = [&](const char* why) {
      p.command = MotorCommand{};
      layer = why;
      arbiter_.reset();
    };
    if (request.hold || !has_goal_) {  // an emergency stop, or waiting for a goal; the survive layer
                                       // still ends the mission
      const bool survive_ends = survive && survive->ends != MissionStatus::kRunning;
      if (survive_ends) p = *survive;
      standStill(survive_ends ? "survive" : request.hold ? "hold" : "wait");
    } else {
      const std::optional<Proposal> reached = s.pose_valid ? goal_seek_.reached(s) : std::nullopt;
      const std::optional<Proposal> avoid = s.pose_valid ? avoid_.propose(s) : std::nullopt;
      const std::optional<Proposal> seek = s.pose_valid ? goal_seek_.propose(s) : std::nullopt;
      p = arbiter_.arbitrate({{"survive", survive}, {"goal", reached}, {"avoid", avoid}, {"goal", seek}}, o_.control_dt_s,
                             &layer);
    }
    // An emergency stop that came during this cycle stops this cycle's command already.
    if (!request.hold && control_ && control_->state() == ControlState::kHeld) standStill("hold");
    command_ = p.command;
    if (command_.v_mps != 0) {  // a turn in place still stands: the body sweeps its own circle
      standing_since_s_.reset();
      looked_after_standing_ = false;
    } else if (!standing_since_s_) {
      standing_since_s_ = frame.time_s;
    }
    command_.tilt_target_rad = tiltForNextFrame();
    io_.command(command_);
    const double ms = msSince(t0);
    cycle_ms_sum += ms;
    ++driving_cycles;
    result.worst_cycle_ms = std::max(result.worst_cycle_ms, ms);
    ++result.cycles;
    if (p.ends == MissionStatus::kReached) ++result.goals_reached;
    if (p.ends == MissionStatus::kReached && o_.wait_for_goals) {
      has_goal_ = false;  // stands and waits for the next goal
      p.ends = MissionStatus::kRunning;
    }
    notifyCycle(frame.time_s, pose, command_, std::move(layer), result.goals_reached, ms);
    if (p.ends != MissionStatus::kRunning) {
      result.status = p.ends;
      result.reason = p.reason;
      break;
    }
    if (control_ && control_->state() == ControlState::kStopping) break;  // within the cycle it was asked in
  }
  io_.command(MotorCommand{});
  if (result.status == MissionStatus::kRunning) {
    result.status = MissionStatus::kStopped;
    result.reason = "stopped through the mission control";
  }
  result.final_estimate = estimator_->pose();
  result.recoveries = avoid_.recoveries();
  result.moving_tracks = moving_.tracksStarted();
  result.moving_traces.assign(moving_.traces().begin(), moving_.traces().end());
  result.compass_used = estimator_->stats().compass_used;
  result.compass_rejected = estimator_->stats().compass_rejected;
  result.visual_used = estimator_->stats().visual_used;
  result.visual_rejected = estimator_->stats().visual_rejected;
  result.slip_corrections = estimator_->stats().slip_corrections;
  result.slip_corrected_m = estimator_->stats().slip_corrected_m;
  result.map_fixes_used = estimator_->stats().map_used;
  result.map_fixes_rejected = estimator_->stats().map_rejected;
  result.last_route = route_;
  result.clock_resets = clock_.resets();
  result.wheel_stalls = wheel_watch_.stalls();
  result.mean_cycle_ms = cycle_ms_sum / std::max(1, driving_cycles);
  if (result.frames > 0) {
    const double n = result.frames;
    result.mean_frame = frame_sum_.per(n);
    result.mean_fuse_ms = fuse_ms_sum_ / n;
    result.mean_route_ms = route_ms_sum_ / n;
  }
  for (MissionObserver* o : observers_) o->onEnd(result, world_grid_);
  return result;
}

}  // namespace stereonav::behavior
