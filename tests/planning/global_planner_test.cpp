// The global planner: cost-to-go over a hand-made world grid, routes around a U-shaped pen, a goal
// walled in, unknown space as optimistic but dearer than seen floor, and the arcs ranked by it.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/planning/arc_planner.hpp"
#include "stereonav/planning/global_planner.hpp"

namespace stereonav::planning {
namespace {

using mapping::CellClass;

constexpr double kCellM = 0.1;

/// A world grid drawn as text, one row a line, the first line at the top (largest y): '#' an
/// obstacle, '.' seen floor, '?' unknown. Cell (i, j) spans [0.1 i, 0.1 (i + 1)) x [0.1 j, ...).
mapping::WorldGrid handMade(const std::vector<std::string>& picture) {
  const int rows = static_cast<int>(picture.size()), cols = static_cast<int>(picture.front().size());
  mapping::WorldGridOptions o;
  o.cell_m = kCellM;
  o.x_min_m = 0, o.y_min_m = 0, o.x_max_m = cols * kCellM, o.y_max_m = rows * kCellM;
  o.clear_along_rays = false;
  mapping::WorldGrid grid(o);
  mapping::TerrainMap local;
  local.reset(mapping::GridGeometry{kCellM, 0.0, 0.0, cols, rows});
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const char c = picture[static_cast<std::size_t>(rows - 1 - j)][static_cast<std::size_t>(i)];
      const int k = local.geometry.index(i, j);
      if (c == '#') {
        local.cls[k] = CellClass::kObstacle;
        local.cause[k] = mapping::ObstacleCause::kObstacle;
        local.ground_m[k] = 0.0f;
        local.top_m[k] = 0.6f;
      } else if (c == '.') {
        local.cls[k] = CellClass::kPassable;
        local.ground_m[k] = 0.0f;
      }
    }
  grid.integrate(local, Pose2{}, Eigen::Vector3d(0, 0, 0.5));
  return grid;
}

std::vector<std::string> open(int cols, int rows, char fill = '.') {
  return std::vector<std::string>(static_cast<std::size_t>(rows), std::string(static_cast<std::size_t>(cols), fill));
}

/// Whether any point of the route lies in an obstacle cell.
bool crossesObstacle(const mapping::WorldGrid& grid, const Route& r) {
  for (const Eigen::Vector2d& p : r.points_m)
    if (grid.classAt(p.x(), p.y()) == CellClass::kObstacle) return true;
  return false;
}

TEST(GlobalPlanner, OnOpenFloorTheCostToGoIsTheDistanceAndTheRouteEndsAtTheGoal) {
  const mapping::WorldGrid grid = handMade(open(40, 30));
  GlobalPlanner planner;
  const Eigen::Vector2d goal(3.55, 1.55), from(0.55, 0.55);
  planner.plan(grid, goal, from);
  // 8-connected steps overestimate a straight line by at most 8 %.
  const double straight = (goal - from).norm();
  EXPECT_GE(planner.costAt(from), straight - 1e-6);
  EXPECT_LE(planner.costAt(from), 1.09 * straight);
  EXPECT_NEAR(planner.costAt(goal), 0.0, 1e-6);
  const Route r = planner.routeFrom(from);
  ASSERT_TRUE(r.reachable);
  EXPECT_LT((r.points_m.back() - goal).norm(), kCellM);
  EXPECT_LT(r.points_m.size(), 40u);
}

TEST(GlobalPlanner, TheRouteFromInsideAUShapedPenLeavesByItsMouth) {
  // A pen open to the west; the robot inside it, the goal east of its back wall.
  std::vector<std::string> p = open(60, 40);
  for (int x = 20; x <= 40; ++x) p[10][x] = p[30][x] = '#';  // its sides (rows 10 and 30 from the top)
  for (int y = 10; y <= 30; ++y) p[y][40] = '#';             // its back wall at x = 4.0 m
  const mapping::WorldGrid grid = handMade(p);
  GlobalPlanner planner;
  const Eigen::Vector2d robot(3.55, 1.95), goal(5.25, 1.95);
  planner.plan(grid, goal, robot);
  const Route r = planner.routeFrom(robot);
  ASSERT_TRUE(r.reachable);
  EXPECT_FALSE(crossesObstacle(grid, r));
  double west_most = 1e9;
  for (const Eigen::Vector2d& q : r.points_m) west_most = std::min(west_most, q.x());
  EXPECT_LT(west_most, 2.0) << "the route must leave the pen by its mouth at x = 2.0 m";
  // Out of the pen (1.6 m west), round a side (1 m north or south) and back east (3.4 m): far more
  // than the 1.7 m straight through the wall.
  EXPECT_GT(r.cost_m, 5.0);
  // Straight-line distance would rank the wall's side of the pen best; the cost-to-go ranks the mouth.
  EXPECT_LT(planner.costAt({2.3, 1.95}), planner.costAt({3.8, 1.95}));
}

TEST(GlobalPlanner, AGoalWalledInHasNoRouteAndAWallNearTheGoalDoesNotHideIt) {
  std::vector<std::string> p = open(40, 30);
  for (int x = 25; x <= 35; ++x) p[5][x] = p[15][x] = '#';
  for (int y = 5; y <= 15; ++y) p[y][25] = p[y][35] = '#';
  const mapping::WorldGrid walled = handMade(p);
  GlobalPlanner planner;
  planner.plan(walled, {3.05, 1.95}, {0.55, 0.55});
  EXPECT_FALSE(planner.routeFrom({0.55, 0.55}).reachable);
  EXPECT_TRUE(std::isinf(planner.costAt({0.55, 0.55})));
  // One wall 0.15 m from the goal: inside the inflation, but the goal's own neighbourhood is not inflated.
  std::vector<std::string> q = open(40, 30);
  for (int y = 0; y < 30; ++y) q[y][32] = '#';
  q[2][32] = q[3][32] = q[4][32] = q[5][32] = q[6][32] = q[7][32] = '.';  // a doorway to the goal's side
  const mapping::WorldGrid near_wall = handMade(q);
  planner.plan(near_wall, {3.05, 1.55}, {0.55, 0.55});
  const Route r = planner.routeFrom({0.55, 0.55});
  ASSERT_TRUE(r.reachable);
  EXPECT_FALSE(crossesObstacle(near_wall, r));
}

TEST(GlobalPlanner, UnknownSpaceIsTraversableButDearerThanSeenFloor) {
  const mapping::WorldGrid unknown = handMade(open(40, 10, '?'));
  const mapping::WorldGrid seen = handMade(open(40, 10, '.'));
  GlobalPlannerOptions o;
  o.unknown_cost = 0.5;
  GlobalPlanner a(o), b(o);
  a.plan(unknown, {3.55, 0.55}, {0.55, 0.55});
  b.plan(seen, {3.55, 0.55}, {0.55, 0.55});
  EXPECT_TRUE(a.routeFrom({0.55, 0.55}).reachable);
  EXPECT_NEAR(a.costAt({0.55, 0.55}), 1.5 * b.costAt({0.55, 0.55}), 1e-3);
}

TEST(GlobalPlanner, TheSearchIsRepeatableAndAChangedCellChangesOnlyWhatItShould) {
  // Planning afresh on the same grid gives the same field; a wall added across the way raises the
  // cost behind it and leaves the cost at the goal's side alone.
  std::vector<std::string> p = open(50, 30);
  const mapping::WorldGrid before = handMade(p);
  for (int y = 0; y < 25; ++y) p[y][25] = '#';
  const mapping::WorldGrid after = handMade(p);
  GlobalPlanner a, b, c;
  a.plan(before, {4.55, 1.55}, {0.55, 1.55});
  b.plan(before, {4.55, 1.55}, {0.55, 1.55});
  c.plan(after, {4.55, 1.55}, {0.55, 1.55});
  EXPECT_EQ(a.costAt({0.55, 1.55}), b.costAt({0.55, 1.55}));
  EXPECT_GT(c.costAt({0.55, 1.55}), a.costAt({0.55, 1.55}) + 0.5);
  EXPECT_NEAR(c.costAt({4.0, 1.55}), a.costAt({4.0, 1.55}), 1e-6);
}

/// A room of walls and unknown patches, changed between plans as a robot's map changes: a few
/// cells at a time, a wall across the way appearing and going again, a whole block, a cell beside
/// the goal. The planner that repairs its field must agree to the unit with one that searches from
/// scratch every time, at every cell, and repair instead of searching where it can.
void expectRepairsEqualSearchesFromScratch(const GlobalPlannerOptions& options) {
  std::vector<std::string> p = open(60, 40);
  for (int y = 5; y < 40; ++y) p[y][20] = '#';
  for (int y = 0; y < 30; ++y) p[y][40] = '#';
  for (int y = 10; y < 16; ++y)
    for (int x = 45; x < 52; ++x) p[y][x] = '?';
  const Eigen::Vector2d goal(5.55, 0.55), robot(0.55, 3.55);
  GlobalPlanner repairing(options);
  std::uint32_t state = 12345u;
  const auto next = [&state](int n) {
    state = state * 1664525u + 1013904223u;
    return static_cast<int>((state >> 8) % static_cast<std::uint32_t>(n));
  };
  int repairs = 0;
  for (int step = 0; step < 40; ++step) {
    if (step % 10 == 3) {
      for (int y = 0; y < 35; ++y) p[y][30] = '#';  // a wall across the way ...
    } else if (step % 10 == 6) {
      for (int y = 0; y < 35; ++y) p[y][30] = '.';  // ... and gone again
    } else if (step == 25) {
      for (int y = 20; y < 30; ++y)
        for (int x = 5; x < 15; ++x) p[y][x] = '#';
    } else if (step == 33) {
      p[39 - 5][54] = '#';  // beside the goal, (5.45, 0.55)
    } else {
      for (int c = 0; c < 3; ++c) p[next(40)][next(60)] = "#.?"[next(3)];
    }
    const mapping::WorldGrid grid = handMade(p);
    repairing.plan(grid, goal, robot);
    GlobalPlanner fresh(options);
    fresh.plan(grid, goal, robot);
    repairs += repairing.lastPlanWasRepair() ? 1 : 0;
    int differing = 0;
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 60; ++i) {
        const Eigen::Vector2d c((i + 0.5) * kCellM, (j + 0.5) * kCellM);
        if (repairing.costAt(c) != fresh.costAt(c)) ++differing;
      }
    EXPECT_EQ(differing, 0) << "step " << step << ", " << repairing.cellsChanged() << " cells changed";
    const Route a = repairing.routeFrom(robot), b = fresh.routeFrom(robot);
    EXPECT_EQ(a.cost_m, b.cost_m) << "step " << step;
    EXPECT_EQ(a.points_m.size(), b.points_m.size()) << "step " << step;
    if (repairing.lastPlanWasRepair()) {
      EXPECT_LT(repairing.cellsExpanded(), fresh.cellsExpanded()) << "step " << step;
    }
  }
  EXPECT_GE(repairs, 20) << "of 39";  // the first plan, and where most routes changed, from scratch
  // A new goal is a new field.
  const mapping::WorldGrid grid = handMade(p);
  repairing.plan(grid, {1.55, 0.55}, robot);
  EXPECT_FALSE(repairing.lastPlanWasRepair());
}

TEST(GlobalPlanner, RepairingTheFieldWhereCellsChangedEqualsSearchingFromScratch) {
  expectRepairsEqualSearchesFromScratch({});
  // Without inflation or costs near walls a new obstacle changes no other cell's cost, only the
  // diagonal steps past its corners.
  GlobalPlannerOptions bare;
  bare.inflation_m = 0, bare.mask_reach_m = 0, bare.mask_cost = 0, bare.near_weight = 0, bare.goal_radius_m = 0;
  expectRepairsEqualSearchesFromScratch(bare);
}

TEST(GlobalPlanner, ArcsAreRankedByTheCostToGoOfTheirEnds) {
  // Two feasible arcs; the straight-line rule takes the one nearer the goal, an EndCost that makes
  // the other cheaper takes that one.
  const mapping::GridGeometry g;
  mapping::TerrainMap map;
  map.reset(g);
  for (int k = 0; k < g.size(); ++k) map.cls[k] = CellClass::kPassable, map.ground_m[k] = 0.0f;
  ArcPlanner arcs(g);
  const Eigen::Vector2d goal(2.5, 0.0);
  const Plan straight = arcs.plan(map, goal);
  ASSERT_EQ(straight.status, PlanStatus::kOk);
  EXPECT_EQ(straight.chosen, 0);  // straight ahead
  Plan routed;
  arcs.plan(map, goal, routed, [](const Eigen::Vector2d& end) { return end.y() > 0.5 ? 0.0 : 10.0 + end.norm(); });
  ASSERT_EQ(routed.status, PlanStatus::kOk);
  EXPECT_GT(arcs.arcs()[static_cast<std::size_t>(routed.chosen)].end.y_m, 0.5);
  EXPECT_EQ(routed.verdicts[static_cast<std::size_t>(routed.chosen)].end_cost_m, 0.0);
  // Ends without a route rank after every end with one, nearest the goal first among themselves.
  Plan none;
  arcs.plan(map, goal, none, [](const Eigen::Vector2d&) { return std::numeric_limits<double>::infinity(); });
  EXPECT_EQ(none.chosen, 0);
}

TEST(GlobalPlanner, BadOptionsAndInputsAreErrors) {
  GlobalPlannerOptions o;
  o.unknown_cost = -1;
  EXPECT_THROW(GlobalPlanner{o}, Error);
  o = {};
  o.inflation_m = std::nan("");
  EXPECT_THROW(GlobalPlanner{o}, Error);
  GlobalPlanner planner;
  const mapping::WorldGrid grid = handMade(open(10, 10));
  EXPECT_THROW(planner.plan(grid, {std::nan(""), 0}, {0.5, 0.5}), Error);
  // A point far outside the grid has no cost and no route (no out-of-range conversion either).
  planner.plan(grid, {0.55, 0.55}, {0.25, 0.25});
  EXPECT_TRUE(std::isinf(planner.costAt({1e12, -1e12})));
  EXPECT_FALSE(planner.routeFrom({1e300, 0}).reachable);
}

}  // namespace
}  // namespace stereonav::planning
