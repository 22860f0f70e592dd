// Registration of a frame against the world grid: the offset of a wrong estimate is found, a right one
// is left alone, a plain wall pins the position only across it, and an empty map says nothing.
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/mapping/map_registration.hpp"

namespace stereonav::mapping {
namespace {

const GridGeometry kGrid = WindowOptions{}.geometry();
const Eigen::Vector3d kCamera(0.1, 0.0, 0.5);
using World = std::function<CellClass(const Eigen::Vector2d&)>;

/// What a frame taken at `truth` sees of `world`, as the cells of its level frame.
TerrainMap seen(const World& world, const Pose2& truth) {
  TerrainMap m;
  m.reset(kGrid);
  const PlanarFrame frame(truth);
  for (int cell = 0; cell < kGrid.size(); ++cell) {
    if (kGrid.centre(cell).x() < 0.4) continue;  // under the camera's view
    const CellClass c = world(frame.toWorld(kGrid.centre(cell)));
    m.cls[cell] = c;
    if (c == CellClass::kUnknown) continue;
    m.ground_m[cell] = 0.0f;
    if (c == CellClass::kObstacle) {
      m.cause[cell] = ObstacleCause::kObstacle;
      m.top_m[cell] = 0.8f;
    }
  }
  return m;
}

/// A corner: a wall across the way at x = 2 m and one along it at y = 1 m; beyond them, unseen.
CellClass corner(const Eigen::Vector2d& p) {
  if ((p.x() >= 2.0 && p.x() < 2.2 && p.y() < 1.2) || (p.y() >= 1.0 && p.y() < 1.2 && p.x() < 2.2)) return CellClass::kObstacle;
  return p.x() < 2.0 && p.y() < 1.0 ? CellClass::kPassable : CellClass::kUnknown;
}
/// A long plain wall along the way at y = 1 m.
CellClass wall(const Eigen::Vector2d& p) {
  if (p.y() >= 1.0 && p.y() < 1.2) return CellClass::kObstacle;
  return p.y() < 1.0 ? CellClass::kPassable : CellClass::kUnknown;
}

WorldGrid mapped(const World& world, const std::vector<Pose2>& from) {
  WorldGrid grid;
  for (const Pose2& pose : from)
    for (int k = 0; k < 5; ++k) grid.integrate(seen(world, pose), pose, kCamera);
  return grid;
}
WorldGrid mapped(const World& world, const Pose2& from) { return mapped(world, std::vector<Pose2>{from}); }

TEST(MapRegistration, FindsTheOffsetOfAWrongEstimate) {
  const Pose2 truth{0.3, -0.2, 0.1};
  const WorldGrid grid = mapped(corner, truth);
  for (const Eigen::Vector2d& error : {Eigen::Vector2d(0.15, -0.1), Eigen::Vector2d(-0.12, 0.2), Eigen::Vector2d(0.07, 0.0)}) {
    const Pose2 estimate{truth.x_m + error.x(), truth.y_m + error.y(), truth.yaw_rad};
    const MapRegistration r = registerToMap(grid, seen(corner, truth), estimate, {});
    ASSERT_TRUE(r.found) << r.why << " for an error of " << error.transpose();
    // Within the quantisation of 10 cm cells turned against the world's by 6 degrees.
    EXPECT_NEAR(r.offset_m.x(), -error.x(), 0.04);
    EXPECT_NEAR(r.offset_m.y(), -error.y(), 0.04);
    EXPECT_GT(r.matched_at_best, r.matched_at_estimate);
    // A corner pins both axes: the spread adds little to the floor of (6 cm)^2.
    EXPECT_LT(r.covariance_m2.diagonal().maxCoeff(), 0.07 * 0.07);
  }
}

TEST(MapRegistration, LeavesARightEstimateAlone) {
  const Pose2 truth{0.0, 0.0, 0.0};
  const WorldGrid grid = mapped(corner, truth);
  const MapRegistration r = registerToMap(grid, seen(corner, truth), truth, {});
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.why, "the estimate agrees with the map");
  EXPECT_NEAR(r.matched_at_estimate, r.cells, 0.3 * r.cells);
}

TEST(MapRegistration, APlainWallPinsThePositionOnlyAcrossIt) {
  const Pose2 truth{0.0, 0.0, 0.0};
  // The wall mapped along its length, so that a shift along it loses nothing.
  const WorldGrid grid = mapped(wall, {Pose2{-2, 0, 0}, Pose2{-1, 0, 0}, truth, Pose2{1, 0, 0}, Pose2{2, 0, 0}});
  const MapRegistration r = registerToMap(grid, seen(wall, truth), Pose2{0.1, 0.15, 0.0}, {});
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_NEAR(r.offset_m.y(), -0.15, 0.03);
  EXPECT_GT(r.covariance_m2(0, 0), 5 * r.covariance_m2(1, 1));  // along the wall: hardly known
}

TEST(MapRegistration, SaysNothingWithoutAMapOrWithoutObstaclesInView) {
  const Pose2 truth{0.0, 0.0, 0.0};
  const MapRegistration empty = registerToMap(WorldGrid{}, seen(corner, truth), truth, {});
  EXPECT_FALSE(empty.found);
  EXPECT_EQ(empty.why, "the map does not know what the frame sees");
  const MapRegistration open = registerToMap(mapped(corner, truth), seen([](auto&) { return CellClass::kPassable; }, truth), truth, {});
  EXPECT_FALSE(open.found);
  EXPECT_EQ(open.why, "too few obstacle cells in view");
  const MapRegistration nan = registerToMap(mapped(corner, truth), seen(corner, truth), Pose2{std::nan(""), 0, 0}, {});
  EXPECT_FALSE(nan.found);
  const MapRegistration far = registerToMap(mapped(corner, truth), seen(corner, truth), Pose2{1e15, -1e15, 0}, {});
  EXPECT_FALSE(far.found);
  EXPECT_EQ(far.why, "the map does not know what the frame sees");
}

TEST(MapRegistration, AnOffsetBeyondTheSearchIsNoFix) {
  const Pose2 truth{0.0, 0.0, 0.0};
  const WorldGrid grid = mapped(corner, truth);
  const MapRegistration r = registerToMap(grid, seen(corner, truth), Pose2{0.6, -0.5, 0.0}, {});
  EXPECT_FALSE(r.found);
}

TEST(MapRegistration, BadOptionsAreOneLineErrors) {
  MapRegistrationOptions o;
  o.step_m = 0;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.max_cells = 2;
  EXPECT_THROW(o.validate(), Error);
  o = {};
  o.min_matched_share = 1.5;
  EXPECT_THROW(o.validate(), Error);
  EXPECT_NO_THROW(MapRegistrationOptions{}.validate());
}

}  // namespace
}  // namespace stereonav::mapping
