#pragma once
// Poses in the world frame (x east, y north, z up; yaw counter-clockwise from x), metres and radians.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stereonav/core/angles.hpp"

namespace stereonav {

/// A planar pose: position on the ground and heading.
struct Pose2 {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

/// A full pose: position and yaw, pitch, roll (Z-Y-X Euler angles of the robot frame: X forward, Y left,
/// Z up). Right-handed, so pitch > 0 is nose DOWN; the climb angle of eq. 5 is -pitch_rad.
struct Pose3 {
  double x_m = 0, y_m = 0, z_m = 0;
  double yaw_rad = 0;    ///< about z, counter-clockwise from x (east)
  double pitch_rad = 0;  ///< about the body's Y (left) axis: > 0 when the nose points down
  double roll_rad = 0;   ///< about the body's x (forward) axis: > 0 when the left side is up

  Pose2 planar() const { return Pose2{x_m, y_m, yaw_rad}; }
  /// Body-to-world rotation, R = Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Matrix3d rotation() const {
    return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  Eigen::Vector3d position() const { return {x_m, y_m, z_m}; }
};

/// A planar pose as a frame on the ground: points of its frame (x forward, y left; the level robot
/// frame's ground plane) to the world and back. cos and sin are taken once.
struct PlanarFrame {
  explicit PlanarFrame(const Pose2& p) : origin(p.x_m, p.y_m), c(std::cos(p.yaw_rad)), s(std::sin(p.yaw_rad)) {}
  Eigen::Vector2d toWorld(const Eigen::Vector2d& local) const {
    return {origin.x() + c * local.x() - s * local.y(), origin.y() + s * local.x() + c * local.y()};
  }
  Eigen::Vector2d toLocal(const Eigen::Vector2d& world) const {
    const double dx = world.x() - origin.x(), dy = world.y() - origin.y();
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  Eigen::Vector2d origin;
  double c, s;
};

/// `to` seen from `from`: its position in from's frame and the heading turned (counter-clockwise).
inline Pose2 relativePose(const Pose2& from, const Pose2& to) {
  const Eigen::Vector2d local = PlanarFrame(from).toLocal({to.x_m, to.y_m});
  return {local.x(), local.y(), angleDifference(to.yaw_rad, from.yaw_rad)};
}

}  // namespace stereonav
