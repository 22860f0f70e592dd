#pragma once
// §IV.B: path choosing over a fan of arcs. Arc 0 runs straight ahead; the others, in pairs to the
// left and right, follow circles whose diameters are multiples of the robot's diameter D, all at the
// same forward speed, so each has its own angular velocity omega = v * curvature = 2 v / (k D).
// An arc is feasible only if every cell it crosses is Passable (the robot-size mask has already
// grown the obstacles by the robot's width, so the arc's centre line stands for its footprint);
// Unknown counts as impassable by default. Among the feasible arcs the nearest rule picks the one
// whose end is nearest the goal; beyond the paper, a scored rule weighs goal distance, clearance and
// heading change, and every rejected arc carries a typed reason and the first cell that failed it.
#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/terrain_map.hpp"

namespace stereonav::planning {

enum class Rejection : std::uint8_t { kNone = 0, kSlope, kStep, kOverhang, kObstacle, kUnknown, kOffMap };
std::string_view toString(Rejection r);

enum class SelectionRule { kNearest, kScored };
std::string_view toString(SelectionRule r);
std::optional<SelectionRule> selectionRuleFromString(std::string_view s);

struct ArcPlannerOptions {
  int arc_count = 23;                ///< odd: the straight arc and (n - 1) / 2 on each side
  double robot_diameter_m = 0.30;    ///< D
  /// Diameters of the side arcs as multiples of D, tightest first; (arc_count - 1) / 2 of them.
  /// The tightest is 2 D (a 0.3 m radius): tighter arcs barely leave the robot's own place and the
  /// blind zone, where nothing can be checked; turning on the spot is the recovery's job.
  std::vector<double> diameter_multiples = {2, 3, 4, 5, 6, 8, 10, 13, 17, 24, 36};
  double arc_length_m = 2.0;         ///< how far along each arc the cells are checked
  double max_turn_rad = 1.9;         ///< tight arcs end once they have turned this much (~110 degrees)
  double speed_mps = 0.3;            ///< the common forward speed
  /// Unknown cells this close to the robot along an arc are tolerated: the camera cannot see the
  /// ground right in front of the robot (at 30 degrees tilt, about the first 0.4 m), and a robot
  /// that has been driving saw those cells from farther back (the world grid remembers them).
  double blind_zone_m = 0.45;
  /// Frontier cells (seen free, unseen space right behind) reject an arc from this far along it.
  double self_zone_m = 0.0;
  bool unknown_is_passable = false;
  SelectionRule rule = SelectionRule::kNearest;
  double weight_goal = 1.0;          ///< scored rule: per metre of end-to-goal distance
  double weight_clearance = 0.5;     ///< ... per metre of clearance missing below clearance_wanted_m
  double clearance_wanted_m = 0.4;
  double weight_heading = 0.2;       ///< ... per radian of heading change
  void validate() const;
};

/// One arc of the fan, in the level robot frame (starts at the origin heading along +X).
struct Arc {
  double curvature_per_m = 0;  ///< > 0 turns left; 0 = straight
  double diameter_m = 0;       ///< of its circle; infinity for the straight arc
  double length_m = 0;
  double omega_radps = 0;      ///< at the common speed
  Pose2 end;                   ///< where it ends (level robot frame)
  std::vector<int> cells;      ///< the cells it crosses, in order along it (cell indices)
  std::vector<float> cell_s_m; ///< distance along the arc where each cell is first entered
  bool leaves_map = false;     ///< the arc runs out of the window before its length
  Pose2 poseAt(double s_m) const;
};

struct ArcVerdict {
  bool feasible = false;
  Rejection reason = Rejection::kNone;
  int failed_cell = -1;         ///< the first cell that failed it
  double failed_at_m = 0;       ///< its distance along the arc
  double end_goal_distance_m = 0;
  /// What the rule weighs of the end: its cost-to-go with an EndCost (infinite ends after every
  /// finite one, in straight-line order), the straight-line distance to the goal without.
  double end_cost_m = 0;
  double clearance_m = 0;       ///< the nearest impassable cell to the arc (scored rule)
  double score = 0;             ///< lower is better
};

enum class PlanStatus { kOk, kNoFeasibleArc };
std::string_view toString(PlanStatus s);

struct Plan {
  PlanStatus status = PlanStatus::kNoFeasibleArc;
  int chosen = -1;                  ///< index into arcs(); -1 without a feasible arc
  double v_mps = 0, omega_radps = 0;
  std::vector<ArcVerdict> verdicts;  ///< one per arc
};

/// The cost-to-go from an arc's end (level robot frame) to the goal, e.g. GlobalPlanner::costAt;
/// infinity where no route leads on. Given, it replaces the straight-line distance in both rules.
using EndCost = std::function<double(const Eigen::Vector2d& end_level_m)>;

class ArcPlanner {
 public:
  ArcPlanner(const mapping::GridGeometry& grid, const ArcPlannerOptions& options = {});
  const std::vector<Arc>& arcs() const { return arcs_; }
  const ArcPlannerOptions& options() const { return options_; }
  /// Checks every arc on `map` (which must have the planner's grid geometry) and picks one for a goal
  /// in the level robot frame. No feasible arc is a status, not an error.
  Plan plan(const mapping::TerrainMap& map, const Eigen::Vector2d& goal_level_m) const;
  void plan(const mapping::TerrainMap& map, const Eigen::Vector2d& goal_level_m, Plan& out,
            const EndCost& end_cost = {}) const;

 private:
  ArcPlannerOptions options_;
  mapping::GridGeometry grid_;
  std::vector<Arc> arcs_;
};

}  // namespace stereonav::planning
