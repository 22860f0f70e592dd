// §IV.B: the fan of arcs, feasibility through passable cells, and the nearest rule.
#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/planning/arc_planner.hpp"

namespace stereonav::planning {
namespace {

using mapping::CellClass;
using mapping::ObstacleCause;

const mapping::GridGeometry kGrid = mapping::WindowOptions{}.geometry();

mapping::TerrainMap allOf(CellClass c) {
  mapping::TerrainMap m;
  m.reset(kGrid);
  std::fill(m.cls.begin(), m.cls.end(), c);
  return m;
}

TEST(ArcPlanner, FanHas23ArcsWithCurvatureFromTheDiameter) {
  const ArcPlanner planner(kGrid);
  const auto& arcs = planner.arcs();
  ASSERT_EQ(arcs.size(), 23u);
  EXPECT_EQ(arcs[0].curvature_per_m, 0.0);
  EXPECT_NEAR(arcs[0].end.x_m, 2.0, 1e-12);
  const ArcPlannerOptions o;
  for (std::size_t k = 0; k < o.diameter_multiples.size(); ++k) {
    const double diameter = o.diameter_multiples[k] * o.robot_diameter_m;
    EXPECT_NEAR(arcs[1 + 2 * k].curvature_per_m, 2.0 / diameter, 1e-12);   // left
    EXPECT_NEAR(arcs[2 + 2 * k].curvature_per_m, -2.0 / diameter, 1e-12);  // right
    EXPECT_NEAR(arcs[1 + 2 * k].omega_radps, o.speed_mps * 2.0 / diameter, 1e-12);
    EXPECT_NEAR(arcs[1 + 2 * k].diameter_m, diameter, 1e-12);
  }
  // Every point of an arc lies on its circle (centre (0, R)).
  const Arc& a = arcs[5];
  const double radius = 1.0 / a.curvature_per_m;
  for (double s = 0; s < a.length_m; s += 0.1) {
    const Pose2 p = a.poseAt(s);
    EXPECT_NEAR(std::hypot(p.x_m, p.y_m - radius), radius, 1e-9);
    EXPECT_NEAR(p.yaw_rad, s * a.curvature_per_m, 1e-12);
  }
}

TEST(ArcPlanner, StraightArcCrossesTheCellsAhead) {
  const ArcPlanner planner(kGrid);
  const Arc& straight = planner.arcs()[0];
  // Row y in [0, 0.1) (the origin's row), from the robot's cell x in [0, 0.1) to x = 2.0 m.
  ASSERT_GE(straight.cells.size(), 20u);
  ASSERT_LE(straight.cells.size(), 21u);
  for (std::size_t c = 0; c < straight.cells.size(); ++c) {
    EXPECT_EQ(kGrid.row(straight.cells[c]), *kGrid.cellAt(0, 0.01) / kGrid.cols);
    EXPECT_EQ(kGrid.col(straight.cells[c]), 3 + static_cast<int>(c));
    EXPECT_NEAR(straight.cell_s_m[c], c == 0 ? 0.0 : 0.1 * c, 0.026);
  }
}

TEST(ArcPlanner, NearestRulePicksTheArcEndingNearestTheGoal) {
  const ArcPlanner planner(kGrid);
  const mapping::TerrainMap free = allOf(CellClass::kPassable);
  EXPECT_EQ(planner.plan(free, {3.0, 0.0}).chosen, 0);  // straight ahead
  const Plan left = planner.plan(free, {1.0, 1.2});
  ASSERT_EQ(left.status, PlanStatus::kOk);
  EXPECT_GT(planner.arcs()[left.chosen].curvature_per_m, 0);
  // It is the nearest among all arcs, by the rule's definition.
  for (const ArcVerdict& v : left.verdicts)
    EXPECT_GE(v.end_goal_distance_m, left.verdicts[left.chosen].end_goal_distance_m);
  EXPECT_NEAR(left.omega_radps, planner.arcs()[left.chosen].omega_radps, 1e-12);
  EXPECT_LT(planner.arcs()[planner.plan(free, {1.0, -1.2}).chosen].curvature_per_m, 0);
}

TEST(ArcPlanner, ObstacleAheadRejectsTheStraightArcWithItsReasonAndCell) {
  const ArcPlanner planner(kGrid);
  mapping::TerrainMap map = allOf(CellClass::kPassable);
  const int wall = *kGrid.cellAt(1.25, 0.05);
  map.cls[wall] = CellClass::kObstacle;
  map.cause[wall] = ObstacleCause::kOverhang;
  mapping::applyRobotMask(3, map);
  const Plan plan = planner.plan(map, {3.0, 0.0});
  EXPECT_FALSE(plan.verdicts[0].feasible);
  EXPECT_EQ(plan.verdicts[0].reason, Rejection::kOverhang);  // the mask carries the overhang's cause
  EXPECT_EQ(plan.verdicts[0].failed_cell, *kGrid.cellAt(1.15, 0.05));  // the mask's first cell
  EXPECT_NEAR(plan.verdicts[0].failed_at_m, 1.1, 0.03);
  ASSERT_EQ(plan.status, PlanStatus::kOk);
  EXPECT_NE(plan.chosen, 0);
  EXPECT_TRUE(plan.verdicts[plan.chosen].feasible);
}

TEST(ArcPlanner, UnknownIsImpassableBeyondTheBlindZoneUnlessAllowed) {
  mapping::TerrainMap map = allOf(CellClass::kUnknown);
  const Plan strict = ArcPlanner(kGrid).plan(map, {3.0, 0.0});
  EXPECT_EQ(strict.status, PlanStatus::kNoFeasibleArc);
  EXPECT_EQ(strict.verdicts[0].reason, Rejection::kUnknown);
  EXPECT_GE(strict.verdicts[0].failed_at_m, ArcPlannerOptions{}.blind_zone_m);
  // With the ground beyond the blind zone seen passable, the blind zone's unknown cells are tolerated.
  for (int cell = 0; cell < kGrid.size(); ++cell)
    if (kGrid.centre(cell).norm() > 0.5) map.cls[cell] = CellClass::kPassable;
  const Plan seen = ArcPlanner(kGrid).plan(map, {3.0, 0.0});
  EXPECT_EQ(seen.chosen, 0);
  EXPECT_FALSE(seen.verdicts[1].feasible);  // the tightest arc stays inside the blind zone: nothing seen on it
  EXPECT_EQ(seen.verdicts[1].reason, Rejection::kUnknown);
  ArcPlannerOptions lax;
  lax.unknown_is_passable = true;
  EXPECT_EQ(ArcPlanner(kGrid, lax).plan(map, {3.0, 0.0}).status, PlanStatus::kOk);
}

TEST(ArcPlanner, FrontierCellsRejectAnArcAsUnknown) {
  mapping::TerrainMap map = allOf(CellClass::kPassable);
  map.cls[*kGrid.cellAt(1.05, 0.05)] = CellClass::kFrontier;
  const Plan plan = ArcPlanner(kGrid).plan(map, {3.0, 0.0});
  EXPECT_EQ(plan.verdicts[0].reason, Rejection::kUnknown);
  EXPECT_EQ(plan.verdicts[0].failed_cell, *kGrid.cellAt(1.05, 0.05));
}

TEST(ArcPlanner, AllBlockedIsAStatusNotAnException) {
  const Plan plan = ArcPlanner(kGrid).plan(allOf(CellClass::kBlocked), {3.0, 0.0});
  EXPECT_EQ(plan.status, PlanStatus::kNoFeasibleArc);
  EXPECT_EQ(plan.chosen, -1);
  EXPECT_EQ(plan.v_mps, 0.0);
  for (const ArcVerdict& v : plan.verdicts) EXPECT_FALSE(v.feasible);
}

TEST(ArcPlanner, ArcsLeavingASmallWindowAreOffMap) {
  mapping::WindowOptions small;
  small.range_m = 1.0;
  const auto g = small.geometry();
  mapping::TerrainMap map;
  map.reset(g);
  std::fill(map.cls.begin(), map.cls.end(), CellClass::kPassable);
  const Plan plan = ArcPlanner(g).plan(map, {3.0, 0.0});
  EXPECT_EQ(plan.verdicts[0].reason, Rejection::kOffMap);
}

TEST(ArcPlanner, ScoredRulePrefersClearanceNearObstacles) {
  ArcPlannerOptions scored;
  scored.rule = SelectionRule::kScored;
  scored.weight_clearance = 5.0;
  mapping::TerrainMap map = allOf(CellClass::kPassable);
  for (double x = 0.5; x < 2.5; x += 0.1) map.cls[*kGrid.cellAt(x, 0.25)] = CellClass::kObstacle;  // a wall on the left
  const Plan nearest = ArcPlanner(kGrid).plan(map, {3.0, 0.0});
  const Plan with_clearance = ArcPlanner(kGrid, scored).plan(map, {3.0, 0.0});
  EXPECT_EQ(nearest.chosen, 0);
  ASSERT_EQ(with_clearance.status, PlanStatus::kOk);
  EXPECT_LT(ArcPlanner(kGrid).arcs()[with_clearance.chosen].curvature_per_m, 0);  // veers away, right
  EXPECT_GT(with_clearance.verdicts[with_clearance.chosen].clearance_m, with_clearance.verdicts[0].clearance_m);
}

TEST(ArcPlanner, BadOptionsAndGoalsAreErrors) {
  ArcPlannerOptions o;
  o.arc_count = 22;
  EXPECT_THROW(ArcPlanner(kGrid, o), Error);
  o = ArcPlannerOptions{};
  o.diameter_multiples.pop_back();
  EXPECT_THROW(ArcPlanner(kGrid, o), Error);
  EXPECT_THROW(ArcPlanner(kGrid).plan(allOf(CellClass::kPassable), {std::nan(""), 0.0}), Error);
}

}  // namespace
}  // namespace stereonav::planning
