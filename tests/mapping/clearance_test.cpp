// What hangs above a cell (issue 19 §1), on frames the simulator renders with their true disparity:
// the floor under a table top lower than the body is seen, yet the cell is not passable; under a top
// higher than the body it is.
#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/mapping/clearance.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::mapping {
namespace {

constexpr double kWheelRadius = 0.05;

// Two tables 2 m ahead of a robot at the origin: one 0.42 m high (lower than the body's 0.5 m) to
// the left, one 0.8 m high to the right, each 1 m square with 5 cm legs at its corners.
const sim::World& tables() {
  static const sim::World w = sim::parseWorld(R"(
bounds: [-1, -3, 7, 3]
start: {x: 0, y: 0}
goal: {x: 6, y: 0}
objects:
  - table: {center: [2.3, 0.8], size: [1.0, 1.0], height: 0.42}
  - table: {center: [2.3, -0.8], size: [1.0, 1.0], height: 0.8}
)",
                                              "two tables");
  return w;
}

/// One frame from the origin with the head tilted down `tilt_deg` (pan 0), mapped and fused.
void look(WorldGrid& grid, double tilt_deg) {
  const double tilt = degToRad(tilt_deg);
  const Pose3 robot{0, 0, kWheelRadius, 0, 0, 0};
  const geometry::Transform cam = geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, tilt);
  const sim::RenderedStereo r = sim::StereoRenderer(tables(), sim::StereoCameraModel{}).render(cam, 1);
  const FrameTransform level = cameraToLevel({}, 0.0, tilt, 0.0, 0.0, kWheelRadius);
  const ObstacleOptions options;
  LocalGrid local;
  local.addDisparity(r.disparity, r.geometry, level);
  TerrainMap map;
  buildTerrainMap(local, options, map);
  std::vector<float> scratch;
  observeClearance(r.disparity, r.geometry, level, options, 0.25, map, scratch);
  grid.integrate(map, Pose2{}, level.camera_level_m);
}

WorldGridOptions requiring(bool clearance) {
  WorldGridOptions o;
  o.body_bands = clearance ? bodyBands(ObstacleOptions{}) : 0;
  return o;
}

TEST(Clearance, BodyBandsSpanTheStepToTheBodysHeight) {
  EXPECT_EQ(bodyBands(ObstacleOptions{}), 0x3FE);  // bands 1..9: 0.05-0.50 m
  EXPECT_DOUBLE_EQ(freeClearanceM(0x3FE), 0.5);
  EXPECT_DOUBLE_EQ(freeClearanceM(0x00E), 0.2);   // bands 1..3
  EXPECT_DOUBLE_EQ(freeClearanceM(0x3FC), 0.0);   // band 1 never seen free
}

TEST(Clearance, FloorSeenUnderALowTopIsNotPassableWhereTheTopIsOutOfView) {
  // Tilted 30 degrees down the view's top edge passes below 0.42 m 1.8 m ahead: the low top is not
  // in view, the floor under it is. The paper's rule makes that floor passable; the clearance rule
  // does not, as the body band above it was never seen free.
  WorldGrid paper(requiring(false)), checked(requiring(true));
  look(paper, 30);
  look(checked, 30);
  EXPECT_EQ(paper.classAt(2.3, 0.8), CellClass::kPassable);
  EXPECT_NE(checked.classAt(2.3, 0.8), CellClass::kPassable);
  EXPECT_EQ(checked.classAt(1.2, 0.0), CellClass::kUnknown);  // 30 degrees alone never sees 0.5 m up there
}

TEST(Clearance, ALowTopIsAnObstacleAndAHighOneIsPassableWithTheFloorSeenUnderBoth) {
  // A frame that looks up (12 degrees) sees the low top from above, one that looks down (30) the
  // floor under both tops; the floor under the low one does not clear it (world_grid.hpp).
  WorldGrid grid(requiring(true));
  look(grid, 12);
  look(grid, 30);
  const auto cell = [&](double x, double y) {
    const auto& o = grid.options();
    return std::pair{static_cast<int>((x - o.x_min_m) / o.cell_m), static_cast<int>((y - o.y_min_m) / o.cell_m)};
  };
  // Under the 0.42 m top: its front half seen from above in the frame that looks up.
  EXPECT_EQ(grid.classAt(2.05, 0.75), CellClass::kObstacle);
  const auto [li, lj] = cell(2.05, 0.75);
  EXPECT_LT(grid.freeClearanceM(li, lj), 0.42);
  // Under the 0.8 m top, between its legs: the whole body band seen free, the floor seen.
  EXPECT_EQ(grid.classAt(2.05, -0.75), CellClass::kPassable);
  const auto [hi, hj] = cell(2.05, -0.75);
  EXPECT_GE(grid.freeClearanceM(hi, hj), 0.5);
  // And the open floor before them.
  EXPECT_EQ(grid.classAt(1.2, 0.0), CellClass::kPassable);
}

}  // namespace
}  // namespace stereonav::mapping
