#pragma once
// What the robot's sensors report (RobotIO's SensorFrame parts), the same from the simulator, a real
// robot or a log.
#include <cstdint>
#include <limits>

#include <Eigen/Core>

namespace stereonav {

struct EncoderReading {
  double time_s = 0;
  std::uint32_t left_ticks = 0, right_ticks = 0;  ///< raw counters, wrapping at 2^counter_bits
};

struct CompassReading {
  double time_s = 0;
  double yaw_rad = 0;  ///< tilt-compensated heading, counter-clockwise from east (the world's yaw)
  double pitch_rad = 0, roll_rad = 0;
  Eigen::Vector3d field_body = Eigen::Vector3d::Zero();  ///< the 3-axis magnetometer [earth field units]
};

/// Beyond the paper: a heading change the camera measured (visual odometry) between two of its frames.
struct VisualHeadingReading {
  double time_s = 0;            ///< the later frame's time
  double reference_time_s = 0;  ///< the earlier frame's time
  double yaw_change_rad = 0;    ///< counter-clockwise, from the earlier frame to the later
  int inliers = 0;              ///< the corners that agreed on it
  /// The robot's planar translation over the interval, in the earlier frame's level robot frame
  /// (x forward, y left) [m]; NaN when the camera gave none (complex_vo checks the wheels' travel by it).
  double forward_m = std::numeric_limits<double>::quiet_NaN();
  double left_m = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace stereonav
