#include "stereonav/sim/simulated_robot_io.hpp"

#include <cmath>

#include "stereonav/core/validate.hpp"

namespace stereonav::sim {

SimulatedRobotIO::SimulatedRobotIO(const World& world, const SimulationOptions& options)
    : options_(options),
      robot_(world, options.robot, options.errors, options.seed),
      renderer_(world, options.camera) {
  requireThat(options.physics_dt_s > 0 && options.physics_dt_s <= 0.1, "simulation.physics_dt_s", options.physics_dt_s,
              "in (0, 0.1] s");
  requireThat(options.compass_period_s >= options.physics_dt_s, "simulation.compass_period_s", options.compass_period_s,
              ">= physics_dt_s");
  options_.mount.validate();
}

void SimulatedRobotIO::command(const MotorCommand& c) {
  command_ = c;
  robot_.setHeadTarget(c.pan_target_rad, c.tilt_target_rad);
}

geometry::Transform SimulatedRobotIO::leftCameraToWorld() const {
  return geometry::robotToWorld(robot_.truePose()) *
         geometry::cameraToRobot(options_.mount, robot_.pan(), robot_.tilt());
}

SensorFrame SimulatedRobotIO::advance(double dt_s, bool want_stereo) {
  // eq. 1 inverted: wheel speeds from the body speeds.
  const double b = options_.robot.wheel_base_m;
  const double left = command_.v_mps - 0.5 * b * command_.omega_radps;
  const double right = command_.v_mps + 0.5 * b * command_.omega_radps;
  SensorFrame frame;
  const int steps = std::max(1, static_cast<int>(std::lround(dt_s / options_.physics_dt_s)));
  for (int i = 0; i < steps; ++i) {
    robot_.step(options_.physics_dt_s, left, right);
    if (robot_.time() + 1e-9 >= next_compass_s_) {
      frame.compass = robot_.readCompass();
      next_compass_s_ += options_.compass_period_s;
    }
  }
  frame.time_s = robot_.time();
  frame.encoders = robot_.readEncoders();
  frame.pan_rad = robot_.pan();
  frame.tilt_rad = robot_.tilt();
  frame.bumper = robot_.collision().has_value();
  if (want_stereo) {
    RenderedStereo r = renderer_.render(leftCameraToWorld(), options_.seed * 7919 + ++frames_);
    frame.stereo = StereoFrame{robot_.time(), std::move(r.left), std::move(r.right), r.geometry};
  }
  return frame;
}

}  // namespace stereonav::sim
