#pragma once
// §III.B, eq. 12 generalised: the stereo head on its pan-tilt unit, and the chain
// camera (left, rectified) -> head -> robot -> world. Frames in docs/frames.md.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stereonav/core/pose.hpp"

namespace stereonav::geometry {

/// Where the stereo head sits on the robot (robot frame: origin at the centre of the wheel axis,
/// X forward, Y left, Z up). The paper's eq. 12 is the case pan = tilt = 0, with the offsets measured
/// from the right camera; stereonav's reference is the left camera, B/2 to the left of the head centre.
struct CameraMount {
  double forward_m = 0.10;   ///< A of eq. 12: head centre ahead of the wheel axis [m]
  double height_m = 0.45;    ///< H of eq. 12: head centre above the wheel axis [m]
  double baseline_m = 0.12;  ///< B of eq. 12 [m]
  void validate() const;
};

/// Rigid transform taking points of frame `from` into frame `to` (p_to = rotation * p_from + translation).
using Transform = Eigen::Isometry3d;

/// Left (reference) camera -> robot, with the head panned (about robot Z, > 0 to the left) and
/// tilted (about the panned Y axis, > 0 looking down) [rad].
Transform cameraToRobot(const CameraMount& mount, double pan_rad, double tilt_rad);

/// Robot -> world for a robot pose.
Transform robotToWorld(const Pose3& robot);

}  // namespace stereonav::geometry
