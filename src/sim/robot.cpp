#include "stereonav/sim/robot.hpp"

#include <algorithm>
#include <cmath>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::sim {

void RobotGeometry::validate() const {
  requireThat(wheel_base_m > 0.05 && wheel_base_m < 2.0, "robot.wheel_base_m", wheel_base_m, "in (0.05, 2) m");
  requireThat(wheel_radius_m > 0.005 && wheel_radius_m < 0.5, "robot.wheel_radius_m", wheel_radius_m, "in (0.005, 0.5) m");
  requireThat(body_length_m > 0.05 && body_width_m > 0.05, "robot.body_width_m", body_width_m, "> 0.05 m");
  requireThat(body_height_m > ground_clearance_m, "robot.body_height_m", body_height_m, "above the ground clearance");
  requireThat(ground_clearance_m >= 0.0, "robot.ground_clearance_m", ground_clearance_m, ">= 0");
  requireInRange("robot.encoder_ticks_per_rev", encoder_ticks_per_rev, 1, 1 << 20);
  requireInRange("robot.encoder_counter_bits", encoder_counter_bits, 8, 32);
  requireThat(max_wheel_speed_mps > 0.0, "robot.max_wheel_speed_mps", max_wheel_speed_mps, "> 0");
  requireThat(max_wheel_accel_mps2 > 0.0, "robot.max_wheel_accel_mps2", max_wheel_accel_mps2, "> 0");
}

void RobotErrors::validate() const {
  requireThat(ed > 0.8 && ed < 1.25, "errors.ed", ed, "in (0.8, 1.25)");
  requireThat(eb > 0.8 && eb < 1.25, "errors.eb", eb, "in (0.8, 1.25)");
  for (const auto& [name, value] : {std::pair{"errors.slip_sigma", slip_sigma}, {"errors.compass_noise_rad", compass_noise_rad},
                                    {"errors.tilt_noise_rad", tilt_noise_rad}}) {
    requireThat(value >= 0.0 && value < 1.0, name, value, "in [0, 1)");
  }
  requireFinite("errors.compass_hard_iron_x", compass_hard_iron_x);
  requireFinite("errors.compass_hard_iron_y", compass_hard_iron_y);
}

RobotErrors RobotErrors::realistic() {
  RobotErrors e;
  e.ed = 1.004;
  e.eb = 1.01;
  e.slip_sigma = 0.005;
  e.compass_noise_rad = degToRad(1.5);
  e.compass_hard_iron_x = 0.05;
  e.compass_hard_iron_y = -0.03;
  e.tilt_noise_rad = degToRad(0.5);
  return e;
}

namespace {

/// Earth: unit horizontal field towards magnetic north (declination east > 0 turns it clockwise),
/// dipping 60 degrees down.
Eigen::Vector3d earthField(const World& world) {
  const double north = 0.5 * std::numbers::pi - world.magnetic_declination_rad;
  return {std::cos(north), std::sin(north), -std::tan(degToRad(60.0))};
}

}  // namespace

double ironHeadingErrorRad(const World& world, double x, double y) {
  const Eigen::Vector3d earth = earthField(world), local = magneticField(world, x, y);
  return angleDifference(std::atan2(local.y(), local.x()), std::atan2(earth.y(), earth.x()));
}

Eigen::Vector3d magneticField(const World& world, double x, double y) {
  Eigen::Vector3d b = earthField(world);
  for (const WorldObject& o : world.objects) {
    if (!o.magnetic) continue;
    // Induced magnetisation draws the field lines towards the object, falling off as 1 / r^3.
    const Eigen::Vector2d to_object = o.centre - Eigen::Vector2d(x, y);
    const double r = std::max(to_object.norm(), o.magnetic->radius_m);
    const double scale = o.magnetic->strength * std::pow(o.magnetic->radius_m / r, 3.0);
    if (to_object.norm() > 1e-9) b.head<2>() += scale * to_object.normalized();
  }
  return b;
}

SimRobot::SimRobot(const World& world, const RobotGeometry& geometry, const RobotErrors& errors, std::uint64_t seed)
    : world_(world), geo_(geometry), err_(errors), rng_(seed) {
  geo_.validate();
  err_.validate();
  pose_.x_m = world.start.x_m;
  pose_.y_m = world.start.y_m;
  pose_.yaw_rad = world.start.yaw_rad;
  followTerrain();
}

Pose3 poseOnTerrain(const World& world, const RobotGeometry& geo, const Pose2& where) {
  const double c = std::cos(where.yaw_rad), s = std::sin(where.yaw_rad);
  const double hl = 0.5 * geo.body_length_m, hw = 0.5 * geo.body_width_m;
  const auto ground = [&](double fwd, double left) {
    return world.groundHeight(where.x_m + fwd * c - left * s, where.y_m + fwd * s + left * c);
  };
  const double front = ground(hl, 0), back = ground(-hl, 0), left = ground(0, hw), right = ground(0, -hw);
  Pose3 p{where.x_m, where.y_m, 0.5 * (front + back) + geo.wheel_radius_m, where.yaw_rad, 0.0, 0.0};
  p.pitch_rad = -std::atan2(front - back, geo.body_length_m);  // nose up on the way up: pitch < 0
  p.roll_rad = std::atan2(left - right, geo.body_width_m);
  return p;
}

void SimRobot::followTerrain() { pose_ = poseOnTerrain(world_, geo_, pose_.planar()); }

namespace {

bool separatedOnAxis(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, Eigen::Vector2d axis) {
  double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
  for (const auto& p : a) {
    a0 = std::min(a0, p.dot(axis));
    a1 = std::max(a1, p.dot(axis));
  }
  for (const auto& p : b) {
    b0 = std::min(b0, p.dot(axis));
    b1 = std::max(b1, p.dot(axis));
  }
  return a1 < b0 || b1 < a0;
}

/// Separating-axis test of two convex polygons.
bool overlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  for (const auto* poly : {&a, &b})
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Eigen::Vector2d e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      if (separatedOnAxis(a, b, Eigen::Vector2d(-e.y(), e.x()))) return false;
    }
  return true;
}

}  // namespace

double SimRobot::clearanceTo(const Eigen::Vector2d& point_m) const {
  const Eigen::Vector2d ax(std::cos(pose_.yaw_rad), std::sin(pose_.yaw_rad)), ay(-ax.y(), ax.x());
  const double hl = 0.5 * geo_.body_length_m, hw = 0.5 * geo_.body_width_m;
  const Eigen::Vector2d d = point_m - Eigen::Vector2d(pose_.x_m, pose_.y_m);
  return Eigen::Vector2d(std::max(0.0, std::abs(d.dot(ax)) - hl), std::max(0.0, std::abs(d.dot(ay)) - hw)).norm();
}

std::optional<Collision> SimRobot::bodyCollision() const {
  const double c = std::cos(pose_.yaw_rad), s = std::sin(pose_.yaw_rad);
  const double hl = 0.5 * geo_.body_length_m, hw = 0.5 * geo_.body_width_m;
  const Eigen::Vector2d centre(pose_.x_m, pose_.y_m), ax(c, s), ay(-s, c);
  const std::vector<Eigen::Vector2d> body = {centre - hl * ax - hw * ay, centre + hl * ax - hw * ay,
                                             centre + hl * ax + hw * ay, centre - hl * ax + hw * ay};
  const double ground = pose_.z_m - geo_.wheel_radius_m;
  const double z_low = ground + geo_.ground_clearance_m, z_high = ground + geo_.body_height_m;
  const auto label = [&](int object) {
    if (object < 0) return Collision{.time_s = 0, .where = Eigen::Vector2d::Zero(), .what = "outer wall", .kind = "wall"};
    const WorldObject& o = world_.objects[static_cast<std::size_t>(object)];
    return Collision{.time_s = 0, .where = Eigen::Vector2d::Zero(), .what = o.label, .kind = o.kind};
  };
  for (const Solid& solid : world_.solids) {
    if (solid.role != SolidRole::kObstacle) continue;
    if (solid.bounds.max().z() <= z_low || solid.bounds.min().z() >= z_high) continue;  // passes under or over
    if (overlap(body, solid.footprint)) return label(solid.object);
  }
  for (const CylinderSolid& cyl : world_.cylinders) {
    if (cyl.z_top_m <= z_low || cyl.z_bottom_m >= z_high) continue;
    if (clearanceTo(cyl.centre) < cyl.radius_m) return label(cyl.object);
  }
  // A step of the ground at the bumpers taller than the clearance (a sill too high to climb).
  for (const double dir : {1.0, -1.0}) {
    const Eigen::Vector2d bumper = centre + dir * hl * ax;
    const double step = world_.groundHeight(bumper.x() + dir * 0.02 * c, bumper.y() + dir * 0.02 * s) -
                        world_.groundHeight(bumper.x(), bumper.y());
    if (step > geo_.ground_clearance_m)
      return Collision{.time_s = 0, .where = Eigen::Vector2d::Zero(), .what = "a step too high to climb", .kind = "step"};
  }
  return std::nullopt;
}

void SimRobot::step(double dt, double left_cmd, double right_cmd) {
  time_s_ += dt;
  const double slew = degToRad(90.0) * dt;  // head slew rate: 90 degrees per second
  pan_rad_ += std::clamp(pan_target_ - pan_rad_, -slew, slew);
  tilt_rad_ += std::clamp(tilt_target_ - tilt_rad_, -slew, slew);
  if (collision_) return;
  const double vmax = geo_.max_wheel_speed_mps, dv = geo_.max_wheel_accel_mps2 * dt;
  v_left_ += std::clamp(std::clamp(left_cmd, -vmax, vmax) - v_left_, -dv, dv);
  v_right_ += std::clamp(std::clamp(right_cmd, -vmax, vmax) - v_right_, -dv, dv);
  // The wheels turn as commanded for nominal wheels; the ground sees the actual diameters (Ed).
  const double r = geo_.wheel_radius_m;
  wheel_angle_left_ += v_left_ / r * dt;
  wheel_angle_right_ += v_right_ / r * dt;
  double d_left = v_left_ * dt * 2.0 / (err_.ed + 1.0), d_right = v_right_ * dt * 2.0 * err_.ed / (err_.ed + 1.0);
  if (err_.slip_sigma > 0.0) {
    d_left += rng_.normal(0.0, err_.slip_sigma * std::sqrt(std::abs(d_left)));
    d_right += rng_.normal(0.0, err_.slip_sigma * std::sqrt(std::abs(d_right)));
  }
  const double du = 0.5 * (d_left + d_right);                 // eq. 3
  const double dtheta = (d_right - d_left) / (geo_.wheel_base_m * err_.eb);  // eq. 4 (counter-clockwise)
  const Pose3 before = pose_;
  const double climb = -pose_.pitch_rad, heading = pose_.yaw_rad + 0.5 * dtheta;
  pose_.x_m += du * std::cos(climb) * std::cos(heading);  // eq. 5, midpoint heading
  pose_.y_m += du * std::cos(climb) * std::sin(heading);
  pose_.yaw_rad = wrapAngle(pose_.yaw_rad + dtheta);
  followTerrain();
  if (auto hit = bodyCollision()) {
    hit->time_s = time_s_;
    hit->where = Eigen::Vector2d(pose_.x_m, pose_.y_m);
    collision_ = std::move(*hit);
    pose_ = before;  // stopped at contact
    v_left_ = v_right_ = 0.0;
    return;
  }
  distance_m_ += std::abs(du);
}

EncoderReading SimRobot::readEncoders() const {
  const double per_rad = geo_.encoder_ticks_per_rev / (2.0 * std::numbers::pi);
  const std::uint64_t mask = geo_.encoder_counter_bits >= 32 ? 0xFFFFFFFFull : (1ull << geo_.encoder_counter_bits) - 1;
  const auto counter = [&](double angle) {
    const auto ticks = static_cast<std::int64_t>(std::floor(angle * per_rad));  // quantised
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(ticks) & mask);  // wraps like the hardware
  };
  return EncoderReading{time_s_, counter(wheel_angle_left_), counter(wheel_angle_right_)};
}

CompassReading SimRobot::readCompass() {
  CompassReading c;
  c.time_s = time_s_;
  const Eigen::Vector3d world_field = magneticField(world_, pose_.x_m, pose_.y_m);
  c.field_body = pose_.rotation().transpose() * world_field + Eigen::Vector3d(err_.compass_hard_iron_x, err_.compass_hard_iron_y, 0);
  c.pitch_rad = pose_.pitch_rad + (err_.tilt_noise_rad > 0 ? rng_.normal(0, err_.tilt_noise_rad) : 0.0);
  c.roll_rad = pose_.roll_rad + (err_.tilt_noise_rad > 0 ? rng_.normal(0, err_.tilt_noise_rad) : 0.0);
  // Tilt compensation with the measured pitch and roll: the field back in the horizontal plane.
  const Eigen::Matrix3d level = (Eigen::AngleAxisd(c.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(c.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Vector3d h = level * c.field_body;
  const double north = 0.5 * std::numbers::pi - world_.magnetic_declination_rad;
  c.yaw_rad = wrapAngle(north - std::atan2(h.y(), h.x()) +
                        (err_.compass_noise_rad > 0 ? rng_.normal(0, err_.compass_noise_rad) : 0.0));
  return c;
}

void SimRobot::setHeadTarget(double pan_rad, double tilt_rad) {
  pan_target_ = std::clamp(pan_rad, -degToRad(170), degToRad(170));
  tilt_target_ = std::clamp(tilt_rad, -degToRad(30), degToRad(80));
}

}  // namespace stereonav::sim
