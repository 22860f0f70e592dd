#include "stereonav/behavior/behaviours.hpp"

#include <algorithm>
#include <cmath>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::behavior {

std::string_view toString(MissionStatus s) {
  switch (s) {
    case MissionStatus::kRunning: return "running";
    case MissionStatus::kReached: return "reached";
    case MissionStatus::kCollision: return "collision";
    case MissionStatus::kSensorFault: return "sensor_fault";
    case MissionStatus::kEmergencyStop: return "emergency_stop";
    case MissionStatus::kTimeout: return "timeout";
    case MissionStatus::kUnreachable: return "unreachable";
    case MissionStatus::kStopped: return "stopped";
  }
  return "?";
}

Eigen::Vector2d Situation::goalLevel() const { return PlanarFrame(pose.planar()).toLocal(goal_m); }

namespace {
Proposal stop(std::string reason, MissionStatus ends = MissionStatus::kRunning) {
  return Proposal{MotorCommand{}, std::move(reason), ends};
}
}  // namespace

void SurviveOptions::validate() const {
  requireThat(sensor_timeout_s > 0, "survive.sensor_timeout_s", sensor_timeout_s, "> 0");
  requireThat(time_limit_s > 0, "survive.time_limit_s", time_limit_s, "> 0");
  requireThat(bumper_confirm_cycles >= 1, "survive.bumper_confirm_cycles", bumper_confirm_cycles, ">= 1");
  requireThat(camera_timeout_s > 0, "survive.camera_timeout_s", camera_timeout_s, "> 0");
  requireThat(camera_blind_grace_s >= 0 && camera_blind_grace_s < camera_timeout_s, "survive.camera_blind_grace_s",
              camera_blind_grace_s, "in [0, survive.camera_timeout_s)");
}

std::optional<Proposal> Survive::propose(const Situation& s) const {
  if (s.bumper && s.bumper_cycles >= o_.bumper_confirm_cycles) return stop("collision felt: stop and hold", MissionStatus::kCollision);
  if (s.bumper) return stop("bumper pressed: stop until it is released or the press is confirmed");
  if (s.emergency_stop) return stop("emergency stop", MissionStatus::kEmergencyStop);
  if (!s.pose_valid) return stop("positioning fault: the pose is not finite", MissionStatus::kSensorFault);
  if (s.seconds_since_encoders > o_.sensor_timeout_s) {
    return stop("encoders silent for longer than the sensor timeout", MissionStatus::kSensorFault);
  }
  if (s.time_s > o_.time_limit_s) return stop("time limit", MissionStatus::kTimeout);
  if (s.wheel_given_up) {
    return stop("a wheel stalled again and again: the motors do not turn as commanded", MissionStatus::kSensorFault);
  }
  if (s.wheel_stalled) return stop("wheel stalled: stand, then try again with a new plan");
  if (s.moving_ahead) return stop("something moved into the way ahead: wait for it to pass");
  if (s.camera_blind) {
    if (s.seconds_camera_blind > o_.camera_timeout_s) {
      return stop(s.camera_out_of_sync ? "camera pair out of sync for longer than the camera timeout"
                                       : "camera blind for longer than the camera timeout",
                  MissionStatus::kSensorFault);
    }
    if (s.seconds_camera_blind >= o_.camera_blind_grace_s) {
      return stop(s.camera_out_of_sync ? "camera pair out of sync: stop until its images agree" : "camera blind: stop until it sees again");
    }
  }
  return std::nullopt;
}

void GoalOptions::validate() const {
  requireThat(threshold_m > 0 && threshold_m < 10, "goal.threshold_m", threshold_m, "in (0, 10) m");
  requireThat(arrival_m > 0 && arrival_m <= threshold_m, "goal.arrival_m", arrival_m, "in (0, goal.threshold_m]");
  requireThat(slow_radius_m > 0, "goal.slow_radius_m", slow_radius_m, "> 0");
  requireThat(speed_mps > 0 && speed_mps <= 2, "goal.speed_mps", speed_mps, "in (0, 2] m/s");
  requireThat(max_omega_radps > 0, "goal.max_omega_radps", max_omega_radps, "> 0");
}

std::optional<Proposal> GoalSeek::reached(const Situation& s) {
  const double d = s.goalDistance();
  const bool closing = d < last_distance_m_ - 1e-4;
  last_distance_m_ = d;
  if (d <= o_.threshold_m && (d <= o_.arrival_m || !closing)) {
    return stop("goal reached: inside the threshold, no longer closing in", MissionStatus::kReached);
  }
  return std::nullopt;
}

std::optional<Proposal> GoalSeek::propose(const Situation& s) const {
  const double d = s.goalDistance();
  const Eigen::Vector2d g = s.goalLevel();
  const double bearing = std::atan2(g.y(), g.x());
  MotorCommand c;
  c.omega_radps = std::clamp(2.0 * bearing, -o_.max_omega_radps, o_.max_omega_radps);
  // Turn on the spot when the goal is well off the heading, slow down near it.
  const double along = std::max(0.0, std::cos(bearing));
  c.v_mps = std::abs(bearing) > 0.5 ? 0.0 : o_.speed_mps * along * std::clamp(d / o_.slow_radius_m, 0.25, 1.0);
  c.pan_target_rad = std::clamp(bearing, -0.7, 0.7);
  return Proposal{c, "goal seeking: straight to the goal", MissionStatus::kRunning};
}

void AvoidOptions::validate() const {
  requireThat(recovery_turn_rad > 0 && recovery_turn_rad < 3.2, "avoid.recovery_turn_rad", recovery_turn_rad, "in (0, pi]");
  requireThat(recovery_omega_radps > 0, "avoid.recovery_omega_radps", recovery_omega_radps, "> 0");
  requireThat(backup_m >= 0 && backup_speed_mps > 0, "avoid.backup", backup_m, "backup_m >= 0, backup_speed_mps > 0");
  requireThat(max_recoveries >= 1, "avoid.max_recoveries", max_recoveries, ">= 1");
  requireThat(no_progress_s > 0, "avoid.no_progress_s", no_progress_s, "> 0");
  requireThat(route_change_m > 0, "avoid.route_change_m", route_change_m, "> 0");
  requireThat(blocked_route_s > 0, "avoid.blocked_route_s", blocked_route_s, "> 0");
  requireThat(blocked_route_people_s >= blocked_route_s, "avoid.blocked_route_people_s", blocked_route_people_s,
              ">= avoid.blocked_route_s");
  requireThat(people_about_s >= 0, "avoid.people_about_s", people_about_s, ">= 0");
  requireThat(turn_sweep_radius_m >= 0, "avoid.turn_sweep_radius_m", turn_sweep_radius_m, ">= 0");
  requireThat(yield_backup_m >= 0 && yield_backup_m <= 1, "avoid.yield_backup_m", yield_backup_m, "in [0, 1] m");
  requireThat(max_yield_s >= 0, "avoid.max_yield_s", max_yield_s, ">= 0");
  requireThat(backup_track_margin_m >= 0 && backup_track_margin_m <= 5, "avoid.backup_track_margin_m", backup_track_margin_m,
              "in [0, 5] m");
}

namespace {
constexpr double kHalfBodyM = 0.15;  ///< the 30 cm body, centred on the wheel axis

/// Whether the strip the body would sweep when backing up `distance_m` is seen free on the map (the
/// camera looks forward: usually it is not known, and the robot does not back up blind). With
/// `near_obstacles`, ground seen free within an obstacle's mask counts too: the robot has just come
/// from there, and it backs up to get its corners away from the obstacle ahead. The mask also covers
/// Unknown cells (Blocked, no ground height): those are not seen free, and stop the back-up (one hid
/// a low table top's edge, which the robot backed into).
bool clearBehind(const mapping::TerrainMap& map, double distance_m, bool near_obstacles) {
  const mapping::GridGeometry& g = map.geometry;
  for (double x = -kHalfBodyM - distance_m; x <= 0.0; x += 0.5 * g.cell_m)
    for (double y = -kHalfBodyM; y <= kHalfBodyM + 1e-9; y += 0.5 * g.cell_m) {
      const auto cell = g.cellAt(x, y);
      if (!cell) return false;
      const mapping::CellClass c = map.cls[*cell];
      const bool free = c == mapping::CellClass::kPassable ||
                        (near_obstacles && (c == mapping::CellClass::kBlocked || c == mapping::CellClass::kFrontier) &&
                         std::isfinite(map.ground_m[*cell]));
      if (!free) return false;
    }
  return true;
}

/// Whether a track lies behind the wheel axis and within its radius and `margin_m` of the strip the
/// body sweeps backing up `distance_m` (AvoidOptions::backup_track_margin_m).
bool trackBehind(const std::vector<TrackedDisc>& tracks, double distance_m, double margin_m) {
  return std::any_of(tracks.begin(), tracks.end(), [&](const TrackedDisc& t) {
    if (t.centre_m.x() >= 0.0) return false;  // ahead of the axis: in view, or the one given way to
    const double dx = std::max(0.0, -kHalfBodyM - distance_m - t.centre_m.x());
    const double dy = std::max(0.0, std::abs(t.centre_m.y()) - kHalfBodyM);
    return std::hypot(dx, dy) < t.radius_m + margin_m;
  });
}

constexpr double kMinBackupM = 0.05;  ///< shorter back-ups are not worth a step

/// Whether any part of an obstacle cell lies within the circle the body's corners sweep when it
/// turns in place.
bool turnCramped(const mapping::TerrainMap& map, double sweep_radius_m) {
  const double half = 0.5 * map.geometry.cell_m;
  for (std::size_t k = 0; k < map.cls.size(); ++k) {
    if (map.cls[k] != mapping::CellClass::kObstacle) continue;
    const Eigen::Vector2d c = map.geometry.centre(static_cast<int>(k));
    // The cell's nearest point to the wheel axis.
    if (std::hypot(std::max(0.0, std::abs(c.x()) - half), std::max(0.0, std::abs(c.y()) - half)) <= sweep_radius_m) return true;
  }
  return false;
}
}  // namespace

void Avoid::resetForNewGoal() {
  const int total = recoveries_total_;
  *this = Avoid(o_);
  recoveries_total_ = total;
}

void Avoid::onNewPlan(const Situation& s) {
  if (!s.plan || !s.planner) return;
  const planning::Plan& p = *s.plan;
  if (p.status == planning::PlanStatus::kOk) {
    // Oscillation damping: keep the arc being driven while it is feasible and nearly as good.
    const bool keep = chosen_ >= 0 && chosen_ < static_cast<int>(p.verdicts.size()) && p.verdicts[chosen_].feasible &&
                      p.verdicts[chosen_].end_cost_m <= p.verdicts[p.chosen].end_cost_m + o_.keep_margin_m;
    chosen_ = keep ? chosen_ : p.chosen;
    recovery_step_ = 0;
    still_blocked_steps_ = 0;
    backing_up_ = false;
    yield_since_s_.reset();
    return;
  }
  chosen_ = -1;
  // Blocked only by what moves, and not in a recovery already: give way, then wait for it to go.
  if (s.blocked_by_moving && recovery_step_ == 0 && (!yield_since_s_ || s.time_s - *yield_since_s_ < o_.max_yield_s)) {
    if (!yield_since_s_) {
      yield_since_s_ = s.time_s;
      planBackUp(s, o_.yield_backup_m, true, false);
    }
    return;
  }
  yield_since_s_.reset();
  // One recovery episode turns one way, first towards the goal's side, in steps, looking for a
  // feasible arc; every third step it backs up a little where the map behind is seen free.
  if (recovery_step_ == 0) {
    const Eigen::Vector2d toward = s.route_ahead_m ? PlanarFrame(s.pose.planar()).toLocal(*s.route_ahead_m) : s.goalLevel();
    recovery_side_ = toward.y() >= 0 ? 1.0 : -1.0;
  }
  ++recovery_step_;
  ++recoveries_total_;
  if (o_.count_steps_blocked_by_moving || !s.blocked_by_moving) ++still_blocked_steps_;
  recovery_goal_yaw_ = wrapAngle(s.pose.yaw_rad + recovery_side_ * o_.recovery_turn_rad);
  // Every third step, and whenever an obstacle is within the circle the body's corners sweep (the
  // arcs may end nearer than that to one), it first backs up where the map behind is seen free.
  const bool cramped = s.map && turnCramped(*s.map, o_.turn_sweep_radius_m);
  planBackUp(s, o_.backup_m, recovery_step_ % 3 == 0 || cramped, cramped);
}

void Avoid::planBackUp(const Situation& s, double want_m, bool wanted, bool near_obstacles) {
  // The map reaches only so far behind the wheel axis (0.3 m); the body's rear is kHalfBodyM behind
  // it, and the strip checked must stay on the map (1 cm short of its edge).
  backup_distance_ = s.map ? std::min(want_m, -s.map->geometry.x_min_m - kHalfBodyM - 0.01) : 0.0;
  // A back-up away from an obstacle the corners would sweep (near_obstacles) is made all the same:
  // turning in place there would hit what stands.
  backing_up_ = wanted && backup_distance_ >= kMinBackupM && clearBehind(*s.map, backup_distance_, near_obstacles) &&
                (!o_.backup_checks_tracks || near_obstacles || !trackBehind(s.tracks, backup_distance_, o_.backup_track_margin_m));
  backup_from_ = s.distance_m;
}

std::optional<Proposal> Avoid::backUpStep(const Situation& s, const char* reason) const {
  if (!backing_up_ || s.distance_m - backup_from_ >= backup_distance_) return std::nullopt;
  MotorCommand c;
  c.v_mps = -o_.backup_speed_mps;
  return Proposal{c, reason, MissionStatus::kRunning};
}

std::optional<Proposal> Avoid::propose(const Situation& s) {
  const bool people_about = s.seconds_since_people <= o_.people_about_s;
  if (s.seconds_route_blocked > (people_about ? o_.blocked_route_people_s : o_.blocked_route_s)) {
    return stop("every route to the goal is blocked by seen obstacles", MissionStatus::kUnreachable);
  }
  const bool routed = std::isfinite(s.route_cost_m);
  const double d = routed ? s.route_cost_m : s.goalDistance();
  if (routed && d > best_remaining_m_ + o_.route_change_m) {  // the map changed the route: a fresh start
    best_remaining_m_ = d;
    best_time_s_ = s.time_s;
  } else if (d < best_remaining_m_ - 0.2) {
    best_remaining_m_ = d;
    best_time_s_ = s.time_s;
  } else if (s.time_s - best_time_s_ > o_.no_progress_s) {
    return stop("no progress towards the goal", MissionStatus::kUnreachable);
  }
  if (still_blocked_steps_ > o_.max_recoveries) return stop("no feasible arc after every recovery", MissionStatus::kUnreachable);
  if (yield_since_s_) {
    if (auto back = backUpStep(s, "giving way: backing up")) return back;
    return stop("giving way: waiting for what moves to pass");
  }
  if (s.direct_path_clear && recovery_step_ == 0) return std::nullopt;  // goal seeking may drive straight there
  if (!s.plan || !s.planner) return stop("waiting for the first map");
  if (recovery_step_ > 0) {
    if (auto back = backUpStep(s, "recovery: backing up")) return back;
    MotorCommand c;
    const double err = angleDifference(recovery_goal_yaw_, s.pose.yaw_rad);
    if (std::abs(err) < 0.05) return stop("recovery: turned, waiting for a new map");
    c.omega_radps = std::copysign(o_.recovery_omega_radps, err);
    c.pan_target_rad = std::copysign(0.6, err);  // look where the robot turns
    return Proposal{c, "recovery: turning in place", MissionStatus::kRunning};
  }
  // A plan this layer was not given (one mapped in the calibration turn, or while held) may have no
  // feasible arc (chosen -1): there is nothing to follow until the next map is taken.
  const int chosen = chosen_ >= 0 ? chosen_ : s.plan->chosen;
  if (chosen < 0 || chosen >= static_cast<int>(s.planner->arcs().size())) return stop("no arc chosen yet: waiting for a new map");
  const planning::Arc& arc = s.planner->arcs()[static_cast<std::size_t>(chosen)];
  MotorCommand c;
  c.v_mps = s.plan->v_mps;
  c.omega_radps = arc.omega_radps;
  // Active sensing: look along the arc, towards where it ends.
  c.pan_target_rad = std::clamp(std::atan2(arc.end.y_m, arc.end.x_m), -0.35, 0.35);  // straight ahead stays in view
  return Proposal{c, "avoid + path planning: following the chosen arc", MissionStatus::kRunning};
}

void ArbiterOptions::validate() const {
  requireThat(max_accel_mps2 > 0, "arbiter.max_accel_mps2", max_accel_mps2, "> 0");
  requireThat(max_angular_accel_radps2 > 0, "arbiter.max_angular_accel_radps2", max_angular_accel_radps2, "> 0");
}

Proposal Arbiter::arbitrate(std::initializer_list<Layer> by_priority, double dt_s, std::string* winner) {
  Proposal p = stop("no layer active");
  std::string_view name = "none";
  for (const Layer& layer : by_priority) {
    if (!layer.proposal) continue;
    p = *layer.proposal;
    name = layer.name;
    break;
  }
  if (winner) *winner = std::string(name);
  if (p.ends != MissionStatus::kRunning || name == "survive") {
    last_ = p.command;  // stop at once: no ramp
    return p;
  }
  const double dv = o_.max_accel_mps2 * dt_s, dw = o_.max_angular_accel_radps2 * dt_s;
  p.command.v_mps = std::clamp(p.command.v_mps, last_.v_mps - dv, last_.v_mps + dv);
  p.command.omega_radps = std::clamp(p.command.omega_radps, last_.omega_radps - dw, last_.omega_radps + dw);
  last_ = p.command;
  return p;
}

bool directPathClear(const mapping::TerrainMap& map, const Eigen::Vector2d& goal, double blind_zone_m) {
  const mapping::GridGeometry& g = map.geometry;
  if (!g.cellAt(goal.x(), goal.y())) return false;
  const double length = goal.norm();
  for (double t = 0.0; t <= length; t += 0.25 * g.cell_m) {
    const Eigen::Vector2d p = goal * (length > 0 ? t / length : 0.0);
    const auto cell = g.cellAt(p.x(), p.y());
    if (!cell) return false;
    const mapping::CellClass c = map.cls[*cell];
    if (c == mapping::CellClass::kPassable) continue;
    if (c == mapping::CellClass::kUnknown && t < blind_zone_m) continue;
    return false;
  }
  return true;
}

}  // namespace stereonav::behavior
