#pragma once
// What the robot's sensors report (RobotIO's SensorFrame parts), the same from the simulator, a real
// robot or a log.
#include <cstdint>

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

}  // namespace stereonav
