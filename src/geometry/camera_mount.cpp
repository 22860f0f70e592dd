#include "stereonav/geometry/camera_mount.hpp"

#include "stereonav/core/validate.hpp"

namespace stereonav::geometry {

void CameraMount::validate() const {
  requireFinite("camera.forward_m", forward_m);
  requireThat(height_m > 0.0 && std::isfinite(height_m), "camera.height_m", height_m, "> 0");
  requireThat(baseline_m > 0.0 && baseline_m < 2.0, "camera.baseline_m", baseline_m, "in (0, 2) m");
}

Transform cameraToRobot(const CameraMount& mount, double pan_rad, double tilt_rad) {
  // Camera axes (x right, y down, z forward) in the head frame (X forward, Y left, Z up).
  Eigen::Matrix3d camera_in_head;
  camera_in_head << 0, 0, 1,  //
      -1, 0, 0,               //
      0, -1, 0;
  const Eigen::Matrix3d head_in_robot =
      (Eigen::AngleAxisd(pan_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  Transform t = Transform::Identity();
  t.linear() = head_in_robot * camera_in_head;
  // The left camera sits B/2 to the left of the head centre (eq. 12 measures from the right camera: Y = x + B/2).
  t.translation() = Eigen::Vector3d(mount.forward_m, 0.0, mount.height_m) +
                    head_in_robot * Eigen::Vector3d(0.0, 0.5 * mount.baseline_m, 0.0);
  return t;
}

Transform robotToWorld(const Pose3& robot) {
  Transform t = Transform::Identity();
  t.linear() = robot.rotation();
  t.translation() = robot.position();
  return t;
}

}  // namespace stereonav::geometry
