// §III.B against the simulator's ground truth: camera -> robot (eq. 12 with pan and tilt) -> level
// frame (pitch and roll removed) -> world, and a rendered frame's grid against the true obstacles.
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/stereo_renderer.hpp"

namespace stereonav::mapping {
namespace {

constexpr double kWheelRadius = 0.05;

struct View {
  Pose3 robot;
  double pan_rad, tilt_rad;
};

sim::RenderedStereo render(const sim::World& w, const View& v) {
  const geometry::Transform cam = geometry::robotToWorld(v.robot) * geometry::cameraToRobot({}, v.pan_rad, v.tilt_rad);
  return sim::StereoRenderer(w, sim::StereoCameraModel{}).render(cam, 1);
}

TEST(Transforms, LevelFramePointsLieOnTheTrueFloorWithPanTiltPitchAndRoll) {
  const sim::World w = sim::parseWorld("bounds: [-10, -10, 10, 10]\nstart: {x: 0, y: 0}\ngoal: {x: 5, y: 5}\n", "flat");
  for (const View& v : {View{{1.0, 2.0, kWheelRadius, 0.3, 0.0, 0.0}, 0.0, degToRad(30)},
                        View{{1.0, 2.0, kWheelRadius, -2.0, degToRad(4), degToRad(-3)}, degToRad(40), degToRad(20)},
                        View{{-3.0, 1.0, kWheelRadius, 2.5, degToRad(-6), degToRad(5)}, degToRad(-90), degToRad(45)}}) {
    const sim::RenderedStereo r = render(w, v);
    const FrameTransform f = cameraToLevel({}, v.pan_rad, v.tilt_rad, v.robot.pitch_rad, v.robot.roll_rad, kWheelRadius);
    const double c = std::cos(v.robot.yaw_rad), s = std::sin(v.robot.yaw_rad);
    int checked = 0;
    for (int vv = r.geometry.height_px / 2; vv < r.geometry.height_px; vv += 7)
      for (int u = 0; u < r.geometry.width_px; u += 7) {
        const float d = r.disparity(u, vv);
        if (!std::isfinite(d)) continue;
        const double z = r.geometry.depthFromDisparity(d);
        if (z > 6.0) continue;  // the far walls
        const Eigen::Vector3d cam(z * (u - r.geometry.cx_px) / r.geometry.focal_px,
                                  z * (vv - r.geometry.cy_px) / r.geometry.focal_px, z);
        const Eigen::Vector3d level = f.camera_to_level * cam;
        EXPECT_NEAR(level.z(), 0.0, 2e-3) << "pixel (" << u << ", " << vv << ")";  // on the floor: height 0
        // ... and where the renderer put it in the world, once turned by the yaw and moved.
        const Eigen::Vector3d world = geometry::robotToWorld(v.robot) * geometry::cameraToRobot({}, v.pan_rad, v.tilt_rad) * cam;
        EXPECT_NEAR(v.robot.x_m + c * level.x() - s * level.y(), world.x(), 2e-3);
        EXPECT_NEAR(v.robot.y_m + s * level.x() + c * level.y(), world.y(), 2e-3);
        ++checked;
      }
    EXPECT_GT(checked, 500);
  }
}

TEST(Transforms, RenderedFrameGridMatchesTheTrueObstacles) {
  const sim::World w = sim::loadWorld("room");
  const View v{{1.6, 2.2, kWheelRadius, 0.0, 0.0, 0.0}, 0.0, degToRad(25)};  // facing the crate, 1.1 m ahead
  const sim::RenderedStereo r = render(w, v);
  LocalGrid grid;
  grid.addDisparity(r.disparity, r.geometry, cameraToLevel({}, 0.0, v.tilt_rad, 0, 0, kWheelRadius));
  TerrainMap map;
  buildTerrainMap(grid, ObstacleOptions{}, map);
  const sim::TraversabilityGrid truth = sim::trueTraversability(w, sim::RobotGeometry{}, 0.1);
  int seen = 0, agree = 0;
  for (int cell = 0; cell < map.geometry.size(); ++cell) {
    const CellClass c = map.cls[cell];
    if (c != CellClass::kObstacle && c != CellClass::kPassable && c != CellClass::kFrontier) continue;
    const Eigen::Vector2d p = map.geometry.centre(cell) + Eigen::Vector2d(v.robot.x_m, v.robot.y_m);
    ++seen;
    agree += (c == CellClass::kObstacle) == (truth.at(p.x(), p.y()) == sim::TrueCell::kObstacle);
  }
  EXPECT_GT(seen, 300);
  EXPECT_GT(static_cast<double>(agree) / seen, 0.97);
  // The crate's face (turned by 15 degrees) crosses the robot's row 1.0 to 1.3 m ahead.
  int face = 0;
  for (double x = 1.05; x < 1.3; x += 0.1) face += map.cls[*map.geometry.cellAt(x, 0.05)] == CellClass::kObstacle;
  EXPECT_GE(face, 1);
  EXPECT_EQ(map.cls[*map.geometry.cellAt(0.75, 0.05)], CellClass::kPassable);  // the floor before it
}

}  // namespace
}  // namespace stereonav::mapping
