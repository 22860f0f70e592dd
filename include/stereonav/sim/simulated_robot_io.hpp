#pragma once
// The simulator behind RobotIO: a SimRobot in a World, its stereo head rendered by StereoRenderer.
// Ground truth (true pose, collisions) stays on this class, outside the interface the stack sees.
// The world's people walk their loops every physics step: each is a cylinder of the scene the robot
// collides with and the cameras see. A person who would come within kPersonSpaceM of the robot's
// body stops until the way is free (people give way; the robot cannot flee everything): that is a
// person's stop, counted apart from the robot's collisions, which are the robot driving into one.
#include <limits>
#include <memory>
#include <vector>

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

/// A person's personal space: nearer than this to the robot's body, a person stops and waits.
inline constexpr double kPersonSpaceM = 0.3;

class SimulatedRobotIO final : public RobotIO {
 public:
  SimulatedRobotIO(const World& world, const SimulationOptions& options);
  void command(const MotorCommand& command) override;
  SensorFrame advance(double dt_s, bool want_stereo) override;

  // Ground truth, for measuring the stack (not part of RobotIO).
  const SimRobot& robot() const { return robot_; }
  /// The left camera's pose in the world now.
  geometry::Transform leftCameraToWorld() const;
  /// The world as it is now: its people where they stand (the scene rendered and collided with).
  const World& scene() const { return scene_; }
  const PeopleEvents& peopleEvents() const { return people_events_; }

 private:
  void movePeople(double dt_s);

  SimulationOptions options_;
  World scene_;  ///< before robot_ and renderer_, which keep a reference to it
  std::size_t people_base_ = 0;  ///< the first person's index in scene_.cylinders
  std::vector<double> walked_m_;
  std::vector<bool> waiting_;
  std::vector<double> stopped_at_m_;  ///< where along its walk each person last stopped at the robot
  PeopleEvents people_events_;
  SimRobot robot_;
  StereoRenderer renderer_;
  MotorCommand command_;
  double next_compass_s_ = 0;
  std::uint64_t frames_ = 0;
};

}  // namespace stereonav::sim
