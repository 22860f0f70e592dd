#include "stereonav/sim/simulated_robot_io.hpp"

#include <cmath>

#include "stereonav/core/validate.hpp"

namespace stereonav::sim {

namespace {

/// The world with each person as a fabric cylinder at the start of its loop, and an object for its label.
World sceneOf(const World& world) {
  World scene = world;
  for (const Person& p : world.people) {
    CylinderSolid c;
    c.centre = p.positionAt(0.0);
    c.radius_m = p.radius_m;
    c.z_top_m = p.height_m;
    c.material = Material::kFabric;
    c.object = static_cast<int>(scene.objects.size());
    scene.cylinders.push_back(c);
    WorldObject o;
    o.kind = "person";
    o.label = p.label;
    o.centre = c.centre;
    o.height_m = p.height_m;
    scene.objects.push_back(o);
  }
  return scene;
}

}  // namespace

SimulatedRobotIO::SimulatedRobotIO(const World& world, const SimulationOptions& options)
    : options_(options),
      scene_(sceneOf(world)),
      people_base_(world.cylinders.size()),
      walked_m_(world.people.size(), 0.0),
      waiting_(world.people.size(), false),
      stopped_at_m_(world.people.size(), -std::numeric_limits<double>::infinity()),
      robot_(scene_, options.robot, options.errors, options.seed),
      renderer_(scene_, options.camera) {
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
    movePeople(options_.physics_dt_s);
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

void SimulatedRobotIO::movePeople(double dt_s) {
  for (std::size_t i = 0; i < scene_.people.size(); ++i) {
    const Person& p = scene_.people[i];
    CylinderSolid& c = scene_.cylinders[people_base_ + i];
    const Eigen::Vector2d next = p.positionAt(walked_m_[i] + p.speed_mps * dt_s);
    const double gap = robot_.clearanceTo(next) - p.radius_m;
    if (gap < kPersonSpaceM) {
      // One stop until the person has walked on 0.3 m (the robot creeping past makes and breaks contact).
      if (!waiting_[i] && !(walked_m_[i] - stopped_at_m_[i] < 0.3)) {
        ++(robot_.wheelSpeedMps() < 0.02 ? people_events_.stops_robot_standing : people_events_.stops_robot_moving);
        stopped_at_m_[i] = walked_m_[i];
      }
      waiting_[i] = true;
    } else {
      waiting_[i] = false;
      walked_m_[i] += p.speed_mps * dt_s;
      c.moved_m += next - c.centre;
      c.centre = next;
    }
    people_events_.closest_m = std::min(people_events_.closest_m, std::max(0.0, robot_.clearanceTo(c.centre) - p.radius_m));
  }
}

}  // namespace stereonav::sim
