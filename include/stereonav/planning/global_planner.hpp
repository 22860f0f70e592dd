#pragma once
// Beyond the paper (issue 19): a global planner over the remembered world grid, whose cost-to-go
// replaces the straight-line distance in the arc choice, as GESTALT's arcs are scored against a
// Field D* cost-to-go on the Mars Exploration Rovers. A Dijkstra search from the goal over the
// 8-connected cells of the world grid gives every cell the cost of the cheapest route from it to
// the goal, in metres:
//  - Obstacle cells, and cells whose centre is nearer than `inflation_m` to one, are impassable;
//  - a cell costs 1 per metre crossed, plus `mask_cost` within `mask_reach_m` of an obstacle (where
//    the local map's robot mask blocks the arcs: a route there is one the arcs may not follow), plus
//    `near_weight` falling linearly to 0 over `near_band_m` beyond that (routes keep off walls),
//    plus `unknown_cost` where the grid is Unknown
//    (optimistic exploration: the robot goes to look, and prefers what it has seen free);
//  - the goal's own neighbourhood (`goal_radius_m`) is never inflated, so a goal near a wall stays
//    reachable.
// The search (Dijkstra with a bucket queue) covers the box of the cells the grid has seen plus the
// robot and the goal, `margin_m` around (unknown space beyond that box costs the same everywhere,
// so a route never needs to go farther out). It is incremental: when the box and the goal are the
// plan before's, only the cells whose cost changed and the cells whose routes led through them (or
// past the corner of one) are searched again, from the cells around them; the field equals a
// search from scratch to the unit. docs/planning.md gives its time on a 20 x 20 m grid.
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "stereonav/mapping/world_grid.hpp"

namespace stereonav::planning {

struct GlobalPlannerOptions {
  bool enabled = true;          ///< off: the paper's rule, the arc end nearest the goal in a straight line
  double inflation_m = 0.2;     ///< the body's half width (0.15 m) and half a cell: impassable
  double mask_reach_m = 0.29;   ///< as far as the 5 x 5 robot mask reaches (2 cells diagonally) ...
  double mask_cost = 30.0;      ///< ... costs this much more per metre (docs/planning.md: 10, 20, 30, 50 tried)
  double near_band_m = 0.4;     ///< extra cost beyond the mask's reach falls to 0 over this distance ...
  double near_weight = 1.5;     ///< ... from this much per metre
  double unknown_cost = 0.25;   ///< extra per metre of Unknown cells
  double margin_m = 1.5;        ///< the search box around what was seen, the robot and the goal
  double goal_radius_m = 0.3;   ///< never inflated around the goal
  bool incremental = true;      ///< repair the field of the plan before; false: search from scratch every pace
  void validate() const;
};

/// The cheapest route from a world point to the goal, as the planner last found it.
struct Route {
  bool reachable = false;              ///< on what the grid knows (unknown cells traversable)
  double cost_m = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2d> points_m;  ///< world frame, from the point to the goal, cell centres
};

class GlobalPlanner {
 public:
  explicit GlobalPlanner(const GlobalPlannerOptions& options = {});
  const GlobalPlannerOptions& options() const { return options_; }

  /// The cost-to-go of every cell of `grid` to `goal_m` (world frame), searched within the box of
  /// the seen cells, `robot_m` and the goal. Keeps the grid's geometry for the queries below.
  void plan(const mapping::WorldGrid& grid, const Eigen::Vector2d& goal_m, const Eigen::Vector2d& robot_m);

  /// The cost-to-go at a world point (bilinear between the cell centres around it where all four are
  /// reachable, the cell's own otherwise); infinity where no route leads to the goal, outside the
  /// searched box, or before the first plan.
  double costAt(const Eigen::Vector2d& p_m) const;
  /// The route from a world point: from the cheapest reachable cell within `reach_m` of it (the
  /// robot's own cell may be inflated when it stands near a wall), down the cost-to-go to the goal.
  Route routeFrom(const Eigen::Vector2d& p_m, double reach_m = 0.35) const;

  int cellsExpanded() const { return expanded_; }  ///< by the last plan
  int cellsSearched() const { return box_cols_ * box_rows_; }
  /// Whether the last plan repaired the field of the plan before (same box and goal) rather than
  /// searching from scratch, and how many cells whose cost changed it started from.
  bool lastPlanWasRepair() const { return repaired_; }
  int cellsChanged() const { return static_cast<int>(changed_.size()); }

 private:
  int boxIndex(int i, int j) const { return (j - j0_) * box_cols_ + (i - i0_); }
  bool inBox(int i, int j) const { return i >= i0_ && j >= j0_ && i < i0_ + box_cols_ && j < j0_ + box_rows_; }
  double cellCost(int i, int j) const;  ///< infinity outside the box
  /// The step costs of the box's cells into `next_step_cost_` (and `dearest_`).
  void computeStepCosts(const mapping::WorldGrid& grid, const Eigen::Vector2d& goal_m);
  /// The integer cost of the edge from box cell k (column i, row j of the box) to its neighbour n8
  /// (kDi/kDj), or kNoEdge: the search's and the repair's one edge rule.
  std::uint32_t edgeUnits(int k, int i, int j, int n8) const;
  /// Dijkstra from `seeds_` (units, cell; their `units_` already set), with the bucket ring.
  void propagate();
  void searchFromScratch(int goal);
  /// The field of the plan before repaired for the cells whose cost changed; false (nothing kept)
  /// where a search from scratch is the cheaper or the only way (the goal's own cell changed).
  bool repair(int goal);

  GlobalPlannerOptions options_;
  // The grid's geometry at the last plan.
  double x_min_m_ = 0, y_min_m_ = 0, cell_m_ = 0.1;
  int i0_ = 0, j0_ = 0, box_cols_ = 0, box_rows_ = 0;
  std::vector<mapping::CellClass> classes_;  ///< per box cell: the grid's class at the last plan
  std::vector<float> step_cost_;   ///< per box cell: cost per metre crossed; infinity = impassable
  std::vector<float> next_step_cost_;  ///< the same for the plan under way
  float dearest_ = 1.0f;           ///< the dearest passable cell's cost, for the bucket ring
  std::vector<float> clearance_;   ///< per box cell: chamfer distance to the nearest Obstacle cell [m]
  std::vector<float> cost_to_go_;  ///< per box cell [m]
  std::vector<std::uint32_t> units_;       ///< the search's integer costs (1/200 cell)
  std::vector<std::int32_t> parent_;       ///< per box cell: the next cell of its route; -1 none
  std::vector<std::vector<int>> buckets_;  ///< its ring of buckets, kept between plans
  std::vector<std::pair<std::uint32_t, int>> seeds_;
  std::vector<int> changed_, invalid_cells_;
  std::vector<std::uint8_t> invalid_;
  bool have_field_ = false;  ///< units_ and parent_ hold a finished search of the box below
  Eigen::Vector2d goal_m_ = Eigen::Vector2d::Zero();
  bool repaired_ = false;
  int expanded_ = 0;
};

}  // namespace stereonav::planning
