// §III.C / §IV.A on synthetic point sets: each obstacle type just inside and just outside its limit.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/mapping/terrain_map.hpp"

namespace stereonav::mapping {
namespace {

// A dense sampling of a height field z(x, y) over the window, as an ideal sensor would see it.
template <typename HeightField>
LocalGrid sampleSurface(HeightField z, double x_from = 0.3, double x_to = 2.9) {
  LocalGrid grid(WindowOptions{}.geometry());
  for (double x = x_from; x < x_to; x += 0.02)
    for (double y = -1.49; y < 1.5; y += 0.02) grid.addPoint(x, y, z(x, y));
  return grid;
}

void addVerticalFace(LocalGrid& grid, double x, double y0, double y1, double z0, double z1) {
  for (double y = y0; y <= y1; y += 0.01)
    for (double z = z0; z <= z1; z += 0.01) grid.addPoint(x, y, z);
}

TerrainMap evaluate(const LocalGrid& grid, const ObstacleOptions& o = {}) {
  TerrainMap map;
  evaluateObstacles(grid, o, map);
  return map;
}

const GridGeometry kGrid = WindowOptions{}.geometry();
int cellAt(double x, double y) { return *kGrid.cellAt(x, y); }

TEST(TerrainMap, FlatFloorIsPassableAndUnseenCellsUnknown) {
  const TerrainMap map = evaluate(sampleSurface([](double, double) { return 0.0; }));
  EXPECT_EQ(map.cls[cellAt(1.55, 0.05)], CellClass::kPassable);
  EXPECT_NEAR(map.ground_m[cellAt(1.55, 0.05)], 0.0, 0.01);
  EXPECT_EQ(map.countOf(CellClass::kObstacle), 0);
  EXPECT_EQ(map.cls[cellAt(0.05, 0.05)], CellClass::kUnknown);  // under the robot: no points
  EXPECT_EQ(map.cls[cellAt(2.95, 0.05)], CellClass::kUnknown);  // beyond the points
}

TEST(TerrainMap, WallIsAnObstacleWithItsCause) {
  LocalGrid grid = sampleSurface([](double, double) { return 0.0; });
  addVerticalFace(grid, 2.05, -0.5, 0.5, 0.0, 1.0);
  const TerrainMap map = evaluate(grid);
  EXPECT_EQ(map.cls[cellAt(2.05, 0.0)], CellClass::kObstacle);
  EXPECT_EQ(map.cause[cellAt(2.05, 0.0)], ObstacleCause::kObstacle);
  EXPECT_EQ(map.cls[cellAt(2.05, 1.0)], CellClass::kPassable);  // beside the wall
  EXPECT_EQ(map.cls[cellAt(1.95, 0.0)], CellClass::kPassable);  // in front of it
}

// A ramp from x = 1 m rising at `slope_deg`.
LocalGrid ramp(double slope_deg) {
  const double t = std::tan(slope_deg * std::numbers::pi / 180.0);
  return sampleSurface([t](double x, double) { return x < 1.0 ? 0.0 : (x - 1.0) * t; });
}

TEST(TerrainMap, RampBelowTheSlopeLimitIsPassable) {
  const TerrainMap map = evaluate(ramp(12.0));
  EXPECT_EQ(map.countOf(CellClass::kObstacle), 0);
  EXPECT_NEAR(map.ground_m[cellAt(2.05, 0.0)], 1.05 * std::tan(12.0 * std::numbers::pi / 180), 0.01);
}

TEST(TerrainMap, RampAboveTheSlopeLimitIsASlopeObstacle) {
  const TerrainMap map = evaluate(ramp(18.0));
  const int cell = cellAt(1.45, 0.0);
  EXPECT_EQ(map.cls[cell], CellClass::kObstacle);
  EXPECT_EQ(map.cause[cell], ObstacleCause::kSlope);
  EXPECT_EQ(map.cls[cellAt(0.85, 0.0)], CellClass::kPassable);  // the floor before it
}

// A ramp 0.6 m wide (y in [0.3, 0.9]) climbing 8 degrees from x = 1 m to a top 0.11 m high: its
// foot is a gentle slope along every row, its sides a drop that no row crosses.
TEST(TerrainMap, ARampsSideIsAStepThoughNoRowCrossesIt) {
  const double t = std::tan(8.0 * std::numbers::pi / 180.0);
  const TerrainMap map = evaluate(sampleSurface([t](double x, double y) {
    return y >= 0.3 && y < 0.9 && x >= 1.0 ? std::min((x - 1.0) * t, 0.11) : 0.0;
  }));
  for (const double x : {2.05, 2.45}) {
    EXPECT_EQ(map.cls[cellAt(x, 0.35)], CellClass::kObstacle) << "the right side, x = " << x;
    EXPECT_EQ(map.cause[cellAt(x, 0.35)], ObstacleCause::kStep);
    EXPECT_EQ(map.cls[cellAt(x, 0.85)], CellClass::kObstacle) << "the left side, x = " << x;
    EXPECT_EQ(map.cls[cellAt(x, 0.25)], CellClass::kPassable) << "the floor beside it";
    EXPECT_EQ(map.cls[cellAt(x, 0.55)], CellClass::kPassable) << "the ramp's middle";
  }
  EXPECT_EQ(map.cls[cellAt(1.15, 0.35)], CellClass::kPassable);  // 1 cm above the floor: climbable
}

TEST(TerrainMap, SlopeLimitIsTheSettingNotAConstant) {
  ObstacleOptions lenient;
  lenient.slope_limit_deg = 25.0;
  EXPECT_EQ(evaluate(ramp(18.0), lenient).countOf(CellClass::kObstacle), 0);
}

// A table top (5 cm thick) over x in [1.5, 2.1], on four legs outside the sampled band.
LocalGrid table(double height_m) {
  LocalGrid grid = sampleSurface([](double, double) { return 0.0; });
  for (double x = 1.5; x <= 2.1; x += 0.01)
    for (double y = -0.4; y <= 0.4; y += 0.01) grid.addPoint(x, y, height_m);
  addVerticalFace(grid, 1.5, -0.4, 0.4, height_m - 0.05, height_m);  // its front edge
  return grid;
}

TEST(TerrainMap, TableLowerThanTheRobotIsAnOverhang) {
  const TerrainMap map = evaluate(table(0.45));  // the robot is 0.50 m tall
  EXPECT_EQ(map.cls[cellAt(1.75, 0.0)], CellClass::kObstacle);
  EXPECT_EQ(map.cause[cellAt(1.75, 0.0)], ObstacleCause::kOverhang);
  // The front edge's cell holds the top's face, 0.40-0.45 m up: its lowest and highest points.
  EXPECT_NEAR(map.low_m[cellAt(1.55, 0.0)], 0.40, 0.02);
  EXPECT_NEAR(map.top_m[cellAt(1.55, 0.0)], 0.45, 0.02);
}

TEST(TerrainMap, TableHigherThanTheRobotIsPassedUnder) {
  const TerrainMap map = evaluate(table(0.58));
  EXPECT_EQ(map.cls[cellAt(1.75, 0.0)], CellClass::kPassable);
  EXPECT_EQ(map.countOf(CellClass::kObstacle), 0);
}

// A sill 8 cm deep across the path at x = 1.5 m.
LocalGrid sill(double height_m) {
  return sampleSurface([height_m](double x, double) { return x >= 1.5 && x < 1.58 ? height_m : 0.0; });
}

TEST(TerrainMap, SillUnderTheClimbableHeightStaysPassable) {
  const TerrainMap map = evaluate(sill(0.025));  // step limit 0.03 m
  EXPECT_EQ(map.countOf(CellClass::kObstacle), 0);
}

TEST(TerrainMap, SillOverTheClimbableHeightIsAStep) {
  const TerrainMap map = evaluate(sill(0.045));
  const int cell = cellAt(1.55, 0.0);
  EXPECT_EQ(map.cls[cell], CellClass::kObstacle);
  EXPECT_TRUE(map.cause[cell] == ObstacleCause::kObstacle || map.cause[cell] == ObstacleCause::kStep)
      << toString(map.cause[cell]);
}

TEST(TerrainMap, BoxTopIsNotTakenForRaisedGround) {
  // A 30 cm box seen from above: its top cells hold only points at 0.3 m, yet must not be Passable.
  LocalGrid grid = sampleSurface([](double x, double y) { return x >= 1.6 && x < 2.0 && std::abs(y) < 0.3 ? 0.3 : 0.0; });
  addVerticalFace(grid, 1.6, -0.3, 0.3, 0.0, 0.3);
  const TerrainMap map = evaluate(grid);
  for (double x : {1.65, 1.75, 1.85, 1.95}) EXPECT_EQ(map.cls[cellAt(x, 0.05)], CellClass::kObstacle) << x;
  EXPECT_EQ(map.cls[cellAt(2.25, 0.05)], CellClass::kPassable);  // the floor behind it
}

TEST(TerrainMap, StrayPointsDoNotMakeObstacles) {
  LocalGrid grid = sampleSurface([](double, double) { return 0.0; });
  for (int k = 0; k < 3; ++k) grid.addPoint(1.55, 0.05, 0.3);  // three outliers in a cell of ~25 points
  EXPECT_EQ(evaluate(grid).countOf(CellClass::kObstacle), 0);
}

TEST(TerrainMap, ThresholdsWidenWithStereoNoise) {
  // A 4.5 cm step at 2.5 m: an obstacle for exact points, within the noise for a short-baseline
  // camera whose heights scatter by ~1 cm there.
  LocalGrid grid = sampleSurface([](double x, double) { return x >= 2.5 ? 0.045 : 0.0; });
  EXPECT_GT(evaluate(grid).countOf(CellClass::kObstacle), 0);
  grid.setNoise(StereoNoise{1.0, 0.12, 490.0, Eigen::Vector3d(0.1, 0, 0.5)});
  EXPECT_GT(grid.noise()->heightSigmaAt(2.5, 0.0), 0.015);
  EXPECT_EQ(evaluate(grid).countOf(CellClass::kObstacle), 0);
}

TEST(TerrainMap, CoverageRuleTurnsThinlySeenStereoCellsUnknown) {
  // Ten points in a cell 1.5 m from a camera 0.5 m up: far fewer than the ~360 pixels a floor cell
  // covers there (f = 490 px, 10 cm cells). Counted without the rule, Unknown with it.
  LocalGrid grid(kGrid);
  for (int k = 0; k < 10; ++k) grid.addPoint(1.52 + 0.005 * k, 0.05, 0.0);
  grid.setNoise(StereoNoise{0.25, 0.12, 490.0, Eigen::Vector3d(0.0, 0, 0.5)});
  EXPECT_EQ(evaluate(grid).cls[cellAt(1.55, 0.05)], CellClass::kPassable);
  ObstacleOptions strict;
  strict.min_coverage = 0.15;
  EXPECT_EQ(evaluate(grid, strict).cls[cellAt(1.55, 0.05)], CellClass::kUnknown);
}

TEST(RobotMask, ClearsPassableAroundEachObstacleAndStaysCleared) {
  GridGeometry g{0.1, 0.0, 0.0, 7, 7};
  TerrainMap map;
  map.reset(g);
  std::fill(map.cls.begin(), map.cls.end(), CellClass::kPassable);
  map.cls[g.index(2, 3)] = CellClass::kObstacle;
  map.cause[g.index(2, 3)] = ObstacleCause::kOverhang;
  map.cls[g.index(4, 3)] = CellClass::kObstacle;
  map.cls[g.index(0, 0)] = CellClass::kUnknown;
  applyRobotMask(3, map);
  // The 3x3 around (2,3) and (4,3): columns 1..5, rows 2..4; the overlap (column 3) stays cleared.
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 7; ++i) {
      const bool masked = i >= 1 && i <= 5 && j >= 2 && j <= 4;
      const CellClass c = map.at(i, j);
      if ((i == 2 || i == 4) && j == 3) {
        EXPECT_EQ(c, CellClass::kObstacle);
      } else if (masked) {
        EXPECT_EQ(c, CellClass::kBlocked) << i << "," << j;
      } else if (i == 0 && j == 0) {
        EXPECT_EQ(c, CellClass::kUnknown);
      } else {
        EXPECT_EQ(c, CellClass::kPassable) << i << "," << j;
      }
    }
  EXPECT_EQ(map.impassableCause(g.index(1, 2)), ObstacleCause::kOverhang);  // carries its obstacle's cause
  applyRobotMask(1, map);  // a 1x1 mask adds nothing: AND keeps what was cleared
  EXPECT_EQ(map.at(3, 3), CellClass::kBlocked);
}

TEST(Frontiers, SeenGroundWithUnseenSpaceBehindIsAFrontierButTheBlindZoneInFrontIsNot) {
  // Ground seen from x = 0.5 to 1.5 m; nothing beyond (a plain wall the matcher cannot see, say) and
  // nothing before (the camera cannot look under its own nose).
  LocalGrid grid = sampleSurface([](double, double) { return 0.0; }, 0.5, 1.5);
  TerrainMap map;
  ObstacleOptions o;
  o.frontiers = false;
  buildTerrainMap(grid, o, map);
  EXPECT_EQ(map.countOf(CellClass::kFrontier), 0);
  EXPECT_EQ(map.cls[cellAt(1.45, 0.05)], CellClass::kPassable);
  buildTerrainMap(grid, ObstacleOptions{}, map);  // viewpoint: the robot's origin (exact points)
  ASSERT_EQ(ObstacleOptions{}.frontier_cells, 7);
  EXPECT_EQ(map.cls[cellAt(1.45, 0.05)], CellClass::kFrontier);  // the last seen rows, three deep
  EXPECT_EQ(map.cls[cellAt(1.35, 0.05)], CellClass::kFrontier);
  EXPECT_EQ(map.cls[cellAt(1.25, 0.05)], CellClass::kFrontier);
  EXPECT_EQ(map.cls[cellAt(1.15, 0.05)], CellClass::kPassable);
  // Unknown space behind the camera was never looked at: it makes no frontier.
  TerrainMap behind;
  behind.reset(kGrid);
  for (int c = 0; c < kGrid.size(); ++c)
    behind.cls[c] = kGrid.centre(c).x() > -0.05 ? CellClass::kPassable : CellClass::kUnknown;
  markFrontiers(7, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d::UnitX(), behind);
  EXPECT_EQ(behind.countOf(CellClass::kFrontier), 0);
  // ... and the robot's own place is never a frontier.
  for (int c = 0; c < kGrid.size(); ++c)
    behind.cls[c] = kGrid.centre(c).x() < 0.4 ? CellClass::kPassable : CellClass::kUnknown;
  markFrontiers(7, Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d::UnitX(), behind, 0.2);
  EXPECT_EQ(behind.cls[cellAt(0.05, 0.05)], CellClass::kPassable);
  EXPECT_EQ(behind.cls[cellAt(0.25, 0.05)], CellClass::kFrontier);
  EXPECT_EQ(map.cls[cellAt(0.55, 0.05)], CellClass::kPassable);  // the unknown before it is nearer the camera
  EXPECT_EQ(map.cls[cellAt(0.15, 0.05)], CellClass::kUnknown);
}

TEST(TerrainMap, NonsensicalThresholdsAreErrorsNamingTheField) {
  const LocalGrid grid(kGrid);
  TerrainMap map;
  ObstacleOptions o;
  o.step_limit_m = 0.6;  // above the overhang limit 0.5
  try {
    evaluateObstacles(grid, o, map);
    FAIL() << "accepted a step limit above the overhang limit";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle.overhang_limit_m"), std::string::npos) << e.what();
  }
  o = ObstacleOptions{};
  o.mask_cells = 2;
  EXPECT_THROW(evaluateObstacles(grid, o, map), Error);
  WindowOptions w;
  w.cell_m = -0.1;
  EXPECT_THROW(w.geometry(), Error);
}

TEST(LocalGrid, IgnoresNonFinitePointsAndPointsOffTheWindow) {
  LocalGrid grid(kGrid);
  EXPECT_FALSE(grid.addPoint(std::nan(""), 0.0, 0.0));
  EXPECT_FALSE(grid.addPoint(1.0, std::numeric_limits<double>::infinity(), 0.0));
  EXPECT_FALSE(grid.addPoint(1.0, 0.0, std::nan("")));
  EXPECT_FALSE(grid.addPoint(50.0, 0.0, 0.0));
  EXPECT_TRUE(grid.addPoint(1.0, 0.0, 0.1));
  const int cell = cellAt(1.0, 0.0);
  EXPECT_EQ(grid.count(cell), 1);
  EXPECT_FLOAT_EQ(grid.minHeight(cell), 0.1f);
  EXPECT_FLOAT_EQ(grid.maxHeight(cell), 0.1f);
}

TEST(LocalGrid, AllInvalidDisparityGivesAnAllUnknownMap) {
  RectifiedGeometry g{64, 48, 50.0, 32.0, 24.0, 0.12, 0.0};
  DisparityImage d(64, 48, std::numeric_limits<float>::quiet_NaN());
  LocalGrid grid(kGrid);
  EXPECT_EQ(grid.addDisparity(d, g, cameraToLevel({}, 0, 0.5, 0, 0, 0.05)), 0);
  EXPECT_EQ(evaluate(grid).countOf(CellClass::kUnknown), kGrid.size());
  EXPECT_THROW(grid.addDisparity(DisparityImage{}, g, cameraToLevel({}, 0, 0.5, 0, 0, 0.05)), Error);
}

}  // namespace
}  // namespace stereonav::mapping
