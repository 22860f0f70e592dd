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

// A wall the matcher finds nothing on (a plain painted face, as a hole in the disparity): the
// floor matched up to its foot says it is there.
class HiddenObstacle : public ::testing::Test {
 protected:
  void SetUp() override { renderFrom(0.5); }
  void renderFrom(double robot_x_m) {
    const sim::World w = sim::parseWorld(
        "bounds: [0, 0, 6, 4]\nstart: {x: 0.5, y: 2}\ngoal: {x: 5, y: 2}\n"
        "objects:\n  - wall: {from: [2.0, 1.0], to: [2.0, 3.0], thickness: 0.1, height: 1.0}\n",
        "wall");
    const View v{{robot_x_m, 2.0, kWheelRadius, 0.0, 0.0, 0.0}, 0.0, degToRad(30)};
    const sim::RenderedStereo r = render(w, v);
    geometry_ = r.geometry;
    frame_ = cameraToLevel({}, 0.0, v.tilt_rad, 0, 0, kWheelRadius);
    // The ground truth, with every point off the floor (the wall) taken out: no match there.
    disparity_ = r.disparity;
    for (int vv = 0; vv < geometry_.height_px; ++vv)
      for (int u = 0; u < geometry_.width_px; ++u) {
        const float d = disparity_(u, vv);
        if (!std::isfinite(d)) continue;
        const double z = geometry_.depthFromDisparity(d);
        const Eigen::Vector3d cam(z * (u - geometry_.cx_px) / geometry_.focal_px,
                                  z * (vv - geometry_.cy_px) / geometry_.focal_px, z);
        if ((frame_.camera_to_level * cam).z() > 0.02 || z > 4.0) disparity_(u, vv) = std::nanf("");
      }
  }
  TerrainMap mapOf(const DisparityImage& d, bool occlusion, int near_from_column_px = 0) {
    LocalGrid grid;
    OcclusionOptions o;
    o.enabled = occlusion;
    o.near_from_column_px = near_from_column_px;
    grid.setOcclusion(o);
    grid.addDisparity(d, geometry_, frame_);
    TerrainMap map;
    evaluateObstacles(grid, ObstacleOptions{}, map);
    return map;
  }
  RectifiedGeometry geometry_;
  FrameTransform frame_;
  DisparityImage disparity_;
};

TEST_F(HiddenObstacle, TheFloorEndingUnderAHoleMarksTheWallsFoot) {
  // The wall's near face stands 1.45 m ahead of the robot (at x = 2.0 - 0.05 in the world).
  const TerrainMap without = mapOf(disparity_, false);
  const TerrainMap with = mapOf(disparity_, true);
  int hidden = 0, elsewhere = 0;
  for (int cell = 0; cell < with.geometry.size(); ++cell) {
    if (with.cause[cell] != ObstacleCause::kHidden) continue;
    const Eigen::Vector2d p = with.geometry.centre(cell);
    EXPECT_EQ(without.cls[cell] == CellClass::kObstacle, false);  // no points said so
    if (std::abs(p.x() - 1.5) <= 0.16 && std::abs(p.y()) < 1.15) ++hidden;  // within a cell of the wall
    else ++elsewhere, ADD_FAILURE() << "hidden at " << p.transpose();
  }
  EXPECT_GE(hidden, 8);  // most of the wall's width in view, 10 cm cells
  EXPECT_EQ(elsewhere, 0);
  // Its columns had floor below the hole: none says something nearer than the floor in view.
  for (int cell = 0; cell < with.geometry.size(); ++cell) EXPECT_NE(with.cause[cell], ObstacleCause::kNear);
  EXPECT_EQ(with.cls[*with.geometry.cellAt(1.0, 0.05)], CellClass::kPassable);  // the floor before it
}

TEST_F(HiddenObstacle, DropoutsInTheFloorAreNoObstacle) {
  // No wall: a band of floor rows without matches, with floor seen again above it.
  DisparityImage d = disparity_;
  for (int vv = 0; vv < geometry_.height_px; ++vv)
    for (int u = 0; u < geometry_.width_px; ++u) {
      if (!std::isfinite(d(u, vv))) d(u, vv) = static_cast<float>(geometry_.disparityFromDepth(3.0));  // far floor-ish
      if (vv >= 300 && vv < 340) d(u, vv) = std::nanf("");
    }
  const TerrainMap map = mapOf(d, true);
  for (int cell = 0; cell < map.geometry.size(); ++cell) EXPECT_NE(map.cause[cell], ObstacleCause::kHidden);
}

TEST_F(HiddenObstacle, AFaceTooNearToShowFloorBelowItMarksTheNearestGround) {
  renderFrom(1.55);  // the wall's face 0.40 m ahead: the bottom of the image already shows it
  const TerrainMap off = mapOf(disparity_, true, 0), on = mapOf(disparity_, true, 128);
  int near = 0;
  for (int cell = 0; cell < on.geometry.size(); ++cell) {
    EXPECT_FALSE(inferred(off.cause[cell]));  // no floor run below the hole: nothing to go by
    EXPECT_NE(on.cause[cell], ObstacleCause::kHidden);  // each such vote says: nearer than the floor in view
    if (on.cause[cell] != ObstacleCause::kNear) continue;
    const Eigen::Vector2d p = on.geometry.centre(cell);
    EXPECT_LT(p.x(), 0.6) << "hidden at " << p.transpose();  // the nearest ground in view, ~0.45 m ahead
    ++near;
  }
  EXPECT_GE(near, 3);
}

TEST(Occlusion, BadOptionsAreErrors) {
  LocalGrid grid;
  OcclusionOptions o;
  o.min_gap_px = 0;
  EXPECT_THROW(grid.setOcclusion(o), Error);
  o = OcclusionOptions{};
  o.floor_tolerance_m = -1;
  EXPECT_THROW(grid.setOcclusion(o), Error);
  o = OcclusionOptions{};
  o.near_from_column_px = -2;
  EXPECT_THROW(grid.setOcclusion(o), Error);
}

}  // namespace
}  // namespace stereonav::mapping
