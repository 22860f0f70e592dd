#pragma once
// The simulated robot: differential drive (eq. 1) with systematic errors (UMBmark's Ed and Eb) and
// random slip, wheel speed and acceleration limits, terrain following (pitch and roll on ramps),
// collisions of its body with obstacles and overhangs; and its sensors: wheel encoders (ticks,
// quantisation, counter wrap), a tilt-compensated compass (3-axis field, noise, hard iron, ferrous
// distortion), and the pan-tilt head (limits, slew rate). Every random draw comes from its own Rng.
//
// Sign convention: yaw is counter-clockwise (DESIGN.md), so the robot turns left when the right wheel
// is faster: omega = (v_R - v_L) / B. The paper's eq. 1 and 4 write v_L - v_R: its heading is clockwise.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/core/sensors.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {

/// What the navigation stack may know about the robot (nominal values).
struct RobotGeometry {
  double wheel_base_m = 0.26;    ///< B of eq. 1-4
  double wheel_radius_m = 0.05;
  double body_length_m = 0.30;
  double body_width_m = 0.30;    ///< the paper's 30 cm robot
  double body_height_m = 0.50;   ///< top of the robot (head included) above the ground
  double ground_clearance_m = 0.03;  ///< what the body clears: sills up to this height are climbed
  int encoder_ticks_per_rev = 2048;
  int encoder_counter_bits = 16;
  double max_wheel_speed_mps = 0.6;
  double max_wheel_accel_mps2 = 1.5;
  void validate() const;
};

/// The simulator's errors and noise, kept apart from what the stack knows.
struct RobotErrors {
  double ed = 1.0;  ///< UMBmark Ed: actual right / left wheel diameter (mean diameter nominal)
  double eb = 1.0;  ///< UMBmark Eb: actual / nominal wheel base
  double slip_sigma = 0.0;  ///< random slip: std of each wheel's travel error per metre travelled
  double compass_noise_rad = 0.0;
  double compass_hard_iron_x = 0.0, compass_hard_iron_y = 0.0;  ///< body-frame offset [earth field units]
  double tilt_noise_rad = 0.0;  ///< pitch/roll sensor noise
  void validate() const;
  /// The defaults of a realistic cheap robot (what `sim drive` and missions use).
  static RobotErrors realistic();
};

struct Collision {
  double time_s = 0;
  Eigen::Vector2d where = Eigen::Vector2d::Zero();
  std::string what;  ///< the object's label
  std::string kind;  ///< the object's kind (box, table, person, ...; "wall" for the outer wall, "step" for a sill too high)
};

/// What the people did to the robot and the robot to them.
struct PeopleEvents {
  int stops_robot_standing = 0;  ///< a person stopped at the robot while it stood (speed < 2 cm/s)
  int stops_robot_moving = 0;    ///< ... while it moved: the robot drove into the person's way
  double closest_m = std::numeric_limits<double>::infinity();  ///< nearest any person came to the body
};

/// The robot standing at a planar pose: height, pitch and roll from the ground under its body.
Pose3 poseOnTerrain(const World& world, const RobotGeometry& geometry, const Pose2& where);

/// The earth field plus ferrous disturbances at a point, world frame [earth field units].
Eigen::Vector3d magneticField(const World& world, double x_m, double y_m);
/// Ground truth for diagnostics: how far the ferrous objects turn the compass at a point, the angle
/// from the earth's horizontal field to the local one [rad, signed, counter-clockwise > 0].
double ironHeadingErrorRad(const World& world, double x_m, double y_m);

class SimRobot {
 public:
  SimRobot(const World& world, const RobotGeometry& geometry, const RobotErrors& errors, std::uint64_t seed);

  /// Advances the simulation by dt with wheel speed commands [m/s] (limited in speed and acceleration).
  /// After a collision the robot stays where it stopped.
  void step(double dt_s, double left_cmd_mps, double right_cmd_mps);

  const Pose3& truePose() const { return pose_; }
  const RobotGeometry& geometry() const { return geo_; }
  double time() const { return time_s_; }
  double distanceTravelled() const { return distance_m_; }
  const std::optional<Collision>& collision() const { return collision_; }
  /// The distance from a point on the ground to the body's outline [m] (0 inside it).
  double clearanceTo(const Eigen::Vector2d& point_m) const;
  /// The faster wheel's actual speed [m/s]: 0 when the robot stands.
  double wheelSpeedMps() const { return std::max(std::abs(v_left_), std::abs(v_right_)); }

  EncoderReading readEncoders() const;
  CompassReading readCompass();

  /// Head: targets are limited to +-170 degrees (pan) and -30..80 degrees (tilt) and approached at
  /// the slew rate.
  void setHeadTarget(double pan_rad, double tilt_rad);
  double pan() const { return pan_rad_; }
  double tilt() const { return tilt_rad_; }

 private:
  void followTerrain();
  /// What the body touches now (time and place left for the caller), if anything.
  std::optional<Collision> bodyCollision() const;

  const World& world_;
  RobotGeometry geo_;
  RobotErrors err_;
  Rng rng_;
  Pose3 pose_;
  double time_s_ = 0, distance_m_ = 0;
  double v_left_ = 0, v_right_ = 0;            ///< actual wheel surface speeds
  double wheel_angle_left_ = 0, wheel_angle_right_ = 0;  ///< [rad], what the encoders count
  double pan_rad_ = 0, tilt_rad_ = 0, pan_target_ = 0, tilt_target_ = 0;
  std::optional<Collision> collision_;
};

}  // namespace stereonav::sim
