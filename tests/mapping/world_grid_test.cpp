// The world grid: fusion in world coordinates, memory of what left the view, forgetting what has gone.
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "seen_floor.hpp"

namespace stereonav::mapping {
namespace {

const GridGeometry kGrid = WindowOptions{}.geometry();

/// A local map whose observed cells are the ones ahead from x_seen_from, with an obstacle at one cell.
TerrainMap frame(std::optional<Eigen::Vector2d> obstacle_local, double x_seen_from = 0.5,
                 ObstacleCause cause = ObstacleCause::kObstacle, float top_m = 0.4f) {
  TerrainMap m = floorSeenFrom(kGrid, x_seen_from);
  if (obstacle_local) {
    const int cell = *kGrid.cellAt(obstacle_local->x(), obstacle_local->y());
    m.cls[cell] = CellClass::kObstacle;
    m.cause[cell] = cause;
    m.ground_m[cell] = 0.0f;
    m.top_m[cell] = top_m;
  }
  return m;
}

const Eigen::Vector3d kCamera(0.1, 0.06, 0.5);

TEST(WorldGrid, FusesInWorldCoordinates) {
  WorldGrid grid;
  const Pose2 pose{1.0, 2.0, std::numbers::pi / 2};  // facing +y
  for (int k = 0; k < 2; ++k) grid.integrate(frame(Eigen::Vector2d(1.55, 0.05)), pose, kCamera);
  // Local (1.55, 0.05) facing +y is world (1 - 0.05, 2 + 1.55).
  EXPECT_EQ(grid.classAt(0.95, 3.55), CellClass::kObstacle);
  EXPECT_EQ(grid.classAt(1.0, 3.0), CellClass::kPassable);
  EXPECT_EQ(grid.classAt(1.0, 1.0), CellClass::kUnknown);  // behind the robot: never seen
  EXPECT_EQ(grid.classAt(-50, 0), CellClass::kUnknown);    // off the grid
}

TEST(WorldGrid, RemembersWhatLeftTheViewAndGivesItBackInAWindow) {
  WorldGrid grid;
  for (int k = 0; k < 2; ++k) grid.integrate(frame(Eigen::Vector2d(1.25, 0.05)), Pose2{0, 0, 0}, kCamera);
  // The robot turns left by 90 degrees: the obstacle is now to its right, out of the camera's view.
  TerrainMap window;
  const Pose2 turned{0, 0, std::numbers::pi / 2};
  grid.window(turned, kGrid, window);
  const auto cell = kGrid.cellAt(0.05, -1.25);
  ASSERT_TRUE(cell);
  EXPECT_EQ(window.cls[*cell], CellClass::kObstacle);
  EXPECT_EQ(window.cause[*cell], ObstacleCause::kObstacle);
}

TEST(WorldGrid, ForgetsAnObstacleThatHasGone) {
  WorldGrid grid;
  for (int k = 0; k < 3; ++k) grid.integrate(frame(Eigen::Vector2d(1.55, 0.05)), Pose2{}, kCamera);
  ASSERT_EQ(grid.classAt(1.55, 0.05), CellClass::kObstacle);
  int frames = 0;
  while (grid.classAt(1.55, 0.05) != CellClass::kPassable && frames < 50) {
    grid.integrate(frame(std::nullopt), Pose2{}, kCamera);
    ++frames;
  }
  EXPECT_EQ(grid.classAt(1.55, 0.05), CellClass::kPassable);
  EXPECT_LE(frames, 12);
}

TEST(WorldGrid, RaysThroughARememberedObstacleClearIt) {
  WorldGridOptions with_rays, without;
  without.clear_along_rays = false;
  WorldGrid a(with_rays), b(without);
  for (WorldGrid* g : {&a, &b}) {
    for (int k = 0; k < 2; ++k) g->integrate(frame(Eigen::Vector2d(1.05, 0.05)), Pose2{}, kCamera);
    // Now the cell itself is not seen (too few points, say) but the ground far behind it is.
    TerrainMap later = frame(std::nullopt, 1.5);
    g->integrate(later, Pose2{}, kCamera);
  }
  EXPECT_LT(a.logOdds(static_cast<int>((1.05 + 10) / 0.1), static_cast<int>((0.05 + 10) / 0.1)),
            b.logOdds(static_cast<int>((1.05 + 10) / 0.1), static_cast<int>((0.05 + 10) / 0.1)));
}

TEST(WorldGrid, AThinObstacleIsNotForgottenWhenTheLocalCellsFallAcrossItsWorldCellDifferently) {
  // A table leg at x = 1.52 m, in the world cell [1.5, 1.6). Seen from the origin its local cell is
  // that world cell; seen from 4 cm further on, its local cell covers world [1.44, 1.54), and the
  // local cell at the world cell's centre is the floor beside the leg. That floor says nothing of the
  // leg, which is still seen: the world cell keeps it (it had been cleared in five frames).
  WorldGrid grid;
  for (int k = 0; k < 2; ++k) grid.integrate(frame(Eigen::Vector2d(1.52, 0.05)), Pose2{}, kCamera);
  ASSERT_EQ(grid.classAt(1.52, 0.05), CellClass::kObstacle);
  for (int k = 0; k < 10; ++k) grid.integrate(frame(Eigen::Vector2d(1.48, 0.05)), Pose2{0.04, 0, 0}, kCamera);
  EXPECT_EQ(grid.classAt(1.52, 0.05), CellClass::kObstacle);
  EXPECT_EQ(grid.classAt(1.45, 0.05), CellClass::kObstacle);  // where the shifted view puts it
  EXPECT_EQ(grid.classAt(1.65, 0.05), CellClass::kPassable);  // the floor beyond is still cleared
}

TEST(WorldGrid, ATableTopIsNotForgottenForTheFloorSeenUnderIt) {
  // A table top 0.47 m up, seen once (a frame looking up); then frames tilted down see only the floor
  // under it and beyond it, the rays passing under the top: no evidence that the top has gone.
  WorldGrid grid;
  for (int k = 0; k < 2; ++k) grid.integrate(frame(Eigen::Vector2d(1.05, 0.05), 0.5, ObstacleCause::kOverhang, 0.47f), Pose2{}, kCamera);
  ASSERT_EQ(grid.classAt(1.05, 0.05), CellClass::kObstacle);
  for (int k = 0; k < 20; ++k) grid.integrate(frame(std::nullopt), Pose2{}, kCamera);
  EXPECT_EQ(grid.classAt(1.05, 0.05), CellClass::kObstacle);
  // A box of the same height would have been forgotten (ForgetsAnObstacleThatHasGone).
  WorldGrid boxes;
  for (int k = 0; k < 2; ++k) boxes.integrate(frame(Eigen::Vector2d(1.05, 0.05), 0.5, ObstacleCause::kObstacle, 0.47f), Pose2{}, kCamera);
  for (int k = 0; k < 20; ++k) boxes.integrate(frame(std::nullopt), Pose2{}, kCamera);
  EXPECT_EQ(boxes.classAt(1.05, 0.05), CellClass::kPassable);
}

TEST(WorldGrid, ARayUnderATableTopsLowestPointSeenLeavesItARayThroughItClearsIt) {
  // A 4 cm table top seen at 0.43-0.47 m in the cell at x = 1.05 m. Rays to the floor 2.9-3 m ahead
  // pass that cell at 0.65-0.68 of the camera's height: from 0.62 m up at 0.40-0.42 m, just under the
  // top (they show the floor under it, nothing about the top: random:101:crowd's table was cleared
  // so and then hit); from 0.675 m up at 0.44-0.46 m, through the top, which has gone then. Seen in
  // one frame only, the top's lowest point is not trusted (a person half out of the view looks so),
  // and the rays just under it clear it, as they would clear anything within its top 10 cm.
  TerrainMap top = frame(Eigen::Vector2d(1.05, 0.05), 0.5, ObstacleCause::kOverhang, 0.47f);
  top.low_m[*kGrid.cellAt(1.05, 0.05)] = 0.43f;
  const TerrainMap far_floor = floorSeenFrom(kGrid, 2.9);
  for (const int frames_seen : {1, 2})
    for (const double camera_z_m : {0.62, 0.675}) {
      WorldGrid grid;
      for (int k = 0; k < frames_seen; ++k) grid.integrate(top, Pose2{}, kCamera);
      ASSERT_EQ(grid.classAt(1.05, 0.05), CellClass::kObstacle);
      for (int k = 0; k < 10; ++k) grid.integrate(far_floor, Pose2{}, Eigen::Vector3d(0.1, 0.06, camera_z_m));
      EXPECT_EQ(grid.classAt(1.05, 0.05) == CellClass::kObstacle, frames_seen == 2 && camera_z_m < 0.65)
          << "seen in " << frames_seen << " frames, camera " << camera_z_m << " m up";
    }
}

TEST(WorldGrid, PoseFarOutsideTheGridChangesNothingAndNaNPoseIsAnError) {
  WorldGrid grid;
  grid.integrate(frame(Eigen::Vector2d(1.25, 0.05)), Pose2{1e9, -1e9, 0.3}, kCamera);
  for (int j = 0; j < grid.rows(); j += 7)
    for (int i = 0; i < grid.cols(); i += 7) EXPECT_EQ(grid.logOdds(i, j), 0.0f);
  TerrainMap window;
  grid.window(Pose2{1e9, 0, 0}, kGrid, window);
  EXPECT_EQ(window.countOf(CellClass::kUnknown), kGrid.size());
  EXPECT_THROW(grid.integrate(frame(std::nullopt), Pose2{std::nan(""), 0, 0}, kCamera), Error);
  EXPECT_THROW(grid.window(Pose2{0, 0, std::nan("")}, kGrid, window), Error);
}

TEST(WorldGrid, BadOptionsAreErrors) {
  WorldGridOptions o;
  o.x_max_m = o.x_min_m;
  EXPECT_THROW(WorldGrid{o}, Error);
  o = WorldGridOptions{};
  o.free_threshold = 1.0f;
  EXPECT_THROW(WorldGrid{o}, Error);
}

}  // namespace
}  // namespace stereonav::mapping
