#pragma once
// The simulator behind RobotIO: a SimRobot in a World, its stereo head rendered by StereoRenderer.
// Ground truth (true pose, collisions) stays on this class, outside the interface the stack sees.
#include <memory>

#include "stereonav/core/robot_io.hpp"
#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/stereo_renderer.hpp"

namespace stereonav::sim {

struct SimulationOptions {
  RobotGeometry robot;
  RobotErrors errors = RobotErrors::realistic();
  geometry::CameraMount mount;
  StereoCameraModel camera;
  double physics_dt_s = 0.01;      ///< integration step, and the encoders' rate (100 Hz)
  double compass_period_s = 0.05;  ///< 20 Hz
  std::uint64_t seed = 1;
};

class SimulatedRobotIO final : public RobotIO {
 public:
  SimulatedRobotIO(const World& world, const SimulationOptions& options);
  void command(const MotorCommand& command) override;
  SensorFrame advance(double dt_s, bool want_stereo) override;

  // Ground truth, for measuring the stack (not part of RobotIO).
  const SimRobot& robot() const { return robot_; }
  /// The left camera's pose in the world now.
  geometry::Transform leftCameraToWorld() const;

 private:
  SimulationOptions options_;
  SimRobot robot_;
  StereoRenderer renderer_;
  MotorCommand command_;
  double next_compass_s_ = 0;
  std::uint64_t frames_ = 0;
};

}  // namespace stereonav::sim
