#include "stereonav/planning/arc_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stereonav/core/validate.hpp"

namespace stereonav::planning {

using mapping::CellClass;
using mapping::ObstacleCause;

std::string_view toString(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kSlope: return "slope";
    case Rejection::kStep: return "step";
    case Rejection::kOverhang: return "overhang";
    case Rejection::kObstacle: return "obstacle";
    case Rejection::kUnknown: return "unknown";
    case Rejection::kOffMap: return "off_map";
  }
  return "?";
}

std::string_view toString(SelectionRule r) { return r == SelectionRule::kNearest ? "nearest" : "scored"; }

std::optional<SelectionRule> selectionRuleFromString(std::string_view s) {
  if (s == "nearest") return SelectionRule::kNearest;
  if (s == "scored") return SelectionRule::kScored;
  return std::nullopt;
}

std::string_view toString(PlanStatus s) { return s == PlanStatus::kOk ? "ok" : "no_feasible_arc"; }

void ArcPlannerOptions::validate() const {
  requireThat(arc_count >= 1 && arc_count % 2 == 1 && arc_count <= 201, "planner.arc_count", arc_count,
              "odd, in [1, 201]");
  requireThat(robot_diameter_m > 0 && robot_diameter_m < 5, "planner.robot_diameter_m", robot_diameter_m, "in (0, 5) m");
  requireThat(static_cast<int>(diameter_multiples.size()) == (arc_count - 1) / 2, "planner.diameter_multiples",
              diameter_multiples.size(), fmt::format("one per side arc: (arc_count - 1) / 2 = {}", (arc_count - 1) / 2));
  for (double m : diameter_multiples)
    requireThat(m > 0 && std::isfinite(m), "planner.diameter_multiples", m, "positive multiples of D");
  requireThat(arc_length_m > 0 && arc_length_m <= 20, "planner.arc_length_m", arc_length_m, "in (0, 20] m");
  requireThat(max_turn_rad > 0 && max_turn_rad <= 6.3, "planner.max_turn_rad", max_turn_rad, "in (0, 2 pi]");
  requireThat(speed_mps > 0 && speed_mps <= 5, "planner.speed_mps", speed_mps, "in (0, 5] m/s");
  requireThat(blind_zone_m >= 0, "planner.blind_zone_m", blind_zone_m, ">= 0");
  requireThat(self_zone_m >= 0 && self_zone_m <= blind_zone_m, "planner.self_zone_m", self_zone_m, "in [0, blind_zone_m]");
  requireThat(weight_goal >= 0 && weight_clearance >= 0 && weight_heading >= 0, "planner weights",
              fmt::format("{}/{}/{}", weight_goal, weight_clearance, weight_heading), "non-negative");
}

Pose2 Arc::poseAt(double s) const {
  const double k = curvature_per_m;
  if (std::abs(k) < 1e-12) return Pose2{s, 0.0, 0.0};
  return Pose2{std::sin(k * s) / k, (1.0 - std::cos(k * s)) / k, k * s};
}

ArcPlanner::ArcPlanner(const mapping::GridGeometry& grid, const ArcPlannerOptions& options)
    : options_(options), grid_(grid) {
  options_.validate();
  std::vector<double> curvatures{0.0};
  for (double m : options_.diameter_multiples) {
    const double k = 2.0 / (m * options_.robot_diameter_m);  // a circle of diameter m D
    curvatures.push_back(k);
    curvatures.push_back(-k);
  }
  const double step = 0.25 * grid.cell_m;
  for (double k : curvatures) {
    Arc a;
    a.curvature_per_m = k;
    a.diameter_m = k == 0 ? std::numeric_limits<double>::infinity() : 2.0 / std::abs(k);
    a.length_m = k == 0 ? options_.arc_length_m : std::min(options_.arc_length_m, options_.max_turn_rad / std::abs(k));
    a.omega_radps = options_.speed_mps * k;
    a.end = a.poseAt(a.length_m);
    for (double s = 0.0;; s = std::min(s + step, a.length_m)) {
      const Pose2 p = a.poseAt(s);
      const auto cell = grid.cellAt(p.x_m, p.y_m);
      if (!cell) {
        a.leaves_map = true;
        break;
      }
      if (a.cells.empty() || a.cells.back() != *cell) {
        a.cells.push_back(*cell);
        a.cell_s_m.push_back(static_cast<float>(s));
      }
      if (s >= a.length_m) break;
    }
    arcs_.push_back(std::move(a));
  }
}

Plan ArcPlanner::plan(const mapping::TerrainMap& map, const Eigen::Vector2d& goal) const {
  Plan p;
  plan(map, goal, p);
  return p;
}

namespace {

Rejection rejectionFor(ObstacleCause c) {
  switch (c) {
    case ObstacleCause::kSlope: return Rejection::kSlope;
    case ObstacleCause::kStep: return Rejection::kStep;
    case ObstacleCause::kOverhang: return Rejection::kOverhang;
    default: return Rejection::kObstacle;
  }
}

/// Distance from each cell to the nearest Obstacle cell, up to `limit_m` (the scored rule's clearance).
std::vector<float> clearanceField(const mapping::TerrainMap& map, double limit_m) {
  const auto& g = map.geometry;
  std::vector<float> field(static_cast<std::size_t>(g.size()), static_cast<float>(limit_m));
  const int r = static_cast<int>(std::ceil(limit_m / g.cell_m));
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.cols; ++i) {
      if (map.at(i, j) != CellClass::kObstacle) continue;
      for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
          if (!g.contains(i + di, j + dj)) continue;
          float& f = field[g.index(i + di, j + dj)];
          f = std::min(f, static_cast<float>(std::hypot(di, dj) * g.cell_m));
        }
    }
  return field;
}

/// An end without a route to the goal ranks after every end with one.
constexpr double kNoRouteM = 1e6;

}  // namespace

void ArcPlanner::plan(const mapping::TerrainMap& map, const Eigen::Vector2d& goal, Plan& out, const EndCost& end_cost) const {
  STEREONAV_CHECK(map.geometry.cols == grid_.cols && map.geometry.rows == grid_.rows &&
                      map.geometry.cell_m == grid_.cell_m && map.geometry.x_min_m == grid_.x_min_m &&
                      map.geometry.y_min_m == grid_.y_min_m,
                  "the map's grid differs from the planner's");
  // Formatted only when wrong (every plan passes here).
  if (!goal.allFinite()) requireThat(false, "goal", fmt::format("({}, {})", goal.x(), goal.y()), "finite");
  const bool scored = options_.rule == SelectionRule::kScored;
  const std::vector<float> clearance = scored ? clearanceField(map, options_.clearance_wanted_m) : std::vector<float>{};
  out.verdicts.assign(arcs_.size(), ArcVerdict{});
  out.chosen = -1;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < arcs_.size(); ++a) {
    const Arc& arc = arcs_[a];
    ArcVerdict& v = out.verdicts[a];
    v.end_goal_distance_m = (Eigen::Vector2d(arc.end.x_m, arc.end.y_m) - goal).norm();
    v.clearance_m = options_.clearance_wanted_m;
    v.feasible = true;
    int first_unknown = -1;
    bool seen_passable = false;
    for (std::size_t c = 0; c < arc.cells.size(); ++c) {
      const int cell = arc.cells[c];
      const CellClass cls = map.cls[cell];
      Rejection why = Rejection::kNone;
      if (cls == CellClass::kObstacle || cls == CellClass::kBlocked) {
        why = rejectionFor(map.impassableCause(cell));
      } else if (cls == CellClass::kFrontier && !options_.unknown_is_passable) {
        // The body would reach into unseen space (but not where it stands now: it is there).
        if (arc.cell_s_m[c] >= options_.self_zone_m) why = Rejection::kUnknown;
      } else if (cls == CellClass::kUnknown && !options_.unknown_is_passable) {
        if (arc.cell_s_m[c] >= options_.blind_zone_m) why = Rejection::kUnknown;
        if (first_unknown < 0) first_unknown = static_cast<int>(c);
      }
      seen_passable |= cls == CellClass::kPassable && arc.cell_s_m[c] >= options_.blind_zone_m;
      if (why != Rejection::kNone) {
        v = ArcVerdict{false, why, cell, arc.cell_s_m[c], v.end_goal_distance_m, 0.0, 0.0};
        break;
      }
      if (scored) v.clearance_m = std::min(v.clearance_m, static_cast<double>(clearance[cell]));
    }
    // Every arc must lead to ground seen passable beyond the blind zone (what the robot stands on and
    // what it cannot see right in front of it are no evidence of a way on).
    if (v.feasible && !seen_passable) {
      const std::size_t at = first_unknown >= 0 ? static_cast<std::size_t>(first_unknown) : arc.cells.size() - 1;
      v = ArcVerdict{false, Rejection::kUnknown, arc.cells[at], arc.cell_s_m[at], v.end_goal_distance_m, 0, 0};
    }
    if (v.feasible && arc.leaves_map) v = ArcVerdict{false, Rejection::kOffMap, -1, arc.length_m, v.end_goal_distance_m, 0, 0};
    if (!v.feasible) continue;
    if (end_cost) {
      const double c = end_cost(Eigen::Vector2d(arc.end.x_m, arc.end.y_m));
      v.end_cost_m = std::isfinite(c) ? c : kNoRouteM + v.end_goal_distance_m;
    } else {
      v.end_cost_m = v.end_goal_distance_m;
    }
    v.score = scored ? options_.weight_goal * v.end_cost_m +
                           options_.weight_clearance * (options_.clearance_wanted_m - v.clearance_m) +
                           options_.weight_heading * std::abs(arc.end.yaw_rad)
                     : v.end_cost_m;
    // Ties go to the straighter arc.
    if (v.score < best - 1e-9 ||
        (std::abs(v.score - best) <= 1e-9 && std::abs(arc.curvature_per_m) < std::abs(arcs_[out.chosen].curvature_per_m))) {
      best = v.score;
      out.chosen = static_cast<int>(a);
    }
  }
  out.status = out.chosen >= 0 ? PlanStatus::kOk : PlanStatus::kNoFeasibleArc;
  out.v_mps = out.chosen >= 0 ? options_.speed_mps : 0.0;
  out.omega_radps = out.chosen >= 0 ? arcs_[out.chosen].omega_radps : 0.0;
}

}  // namespace stereonav::planning
