#include "stereonav/planning/global_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "stereonav/core/validate.hpp"

namespace stereonav::planning {

using mapping::CellClass;

void GlobalPlannerOptions::validate() const {
  requireThat(inflation_m >= 0 && inflation_m < 2, "global_planner.inflation_m", inflation_m, "in [0, 2) m");
  requireThat(mask_reach_m >= inflation_m && mask_reach_m < 2, "global_planner.mask_reach_m", mask_reach_m,
              "in [global_planner.inflation_m, 2) m");
  requireThat(mask_cost >= 0 && mask_cost <= 100, "global_planner.mask_cost", mask_cost, "in [0, 100]");
  requireThat(near_band_m >= 0 && near_band_m < 5, "global_planner.near_band_m", near_band_m, "in [0, 5) m");
  requireThat(near_weight >= 0 && near_weight <= 100, "global_planner.near_weight", near_weight, "in [0, 100]");
  requireThat(unknown_cost >= 0 && unknown_cost <= 100, "global_planner.unknown_cost", unknown_cost, "in [0, 100]");
  requireThat(margin_m >= 0 && margin_m <= 50, "global_planner.margin_m", margin_m, "in [0, 50] m");
  requireThat(goal_radius_m >= 0 && goal_radius_m < 5, "global_planner.goal_radius_m", goal_radius_m, "in [0, 5) m");
}

GlobalPlanner::GlobalPlanner(const GlobalPlannerOptions& options) : options_(options) { options_.validate(); }

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kDiagonal = 1.41421356f;
constexpr float kUnitsPerCell = 200.0f;  ///< the search's integer costs: 1/200 cell
constexpr float kDiagonalUnits = kDiagonal * kUnitsPerCell;
constexpr std::uint32_t kUnreached = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t kNoEdge = std::numeric_limits<std::uint32_t>::max();
constexpr int kDi[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDj[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// The index of the cell holding a world coordinate, clamped to [lo, hi] (in double first).
int clampedCell(double v_m, double min_m, double cell_m, int lo, int hi) {
  return static_cast<int>(std::clamp(std::floor((v_m - min_m) / cell_m), static_cast<double>(lo), static_cast<double>(hi)));
}

/// Two-pass chamfer distance (1, sqrt 2 cells) to the nearest seed cell; `d` holds 0 at the seeds
/// and infinity elsewhere on entry. Each row takes the row before it first (independent cells, which
/// the compiler vectorises), then its own neighbour along the row (a chain): the same minima as
/// taking each cell's four neighbours in turn.
void chamfer(std::vector<float>& d, int cols, int rows, float cell_m) {
  const float a = cell_m, b = kDiagonal * cell_m;
  const auto fromRow = [&](float* v, const float* r) {
    v[0] = std::min(v[0], r[0] + a);
    if (cols > 1) v[0] = std::min(v[0], r[1] + b);
    for (int i = 1; i + 1 < cols; ++i) v[i] = std::min(v[i], std::min(r[i] + a, std::min(r[i - 1], r[i + 1]) + b));
    if (cols > 1) v[cols - 1] = std::min(v[cols - 1], std::min(r[cols - 1] + a, r[cols - 2] + b));
  };
  for (int j = 0; j < rows; ++j) {
    float* v = d.data() + static_cast<std::ptrdiff_t>(j) * cols;
    if (j > 0) fromRow(v, v - cols);
    for (int i = 1; i < cols; ++i) v[i] = std::min(v[i], v[i - 1] + a);
  }
  for (int j = rows - 1; j >= 0; --j) {
    float* v = d.data() + static_cast<std::ptrdiff_t>(j) * cols;
    if (j + 1 < rows) fromRow(v, v + cols);
    for (int i = cols - 2; i >= 0; --i) v[i] = std::min(v[i], v[i + 1] + a);
  }
}

}  // namespace

void GlobalPlanner::plan(const mapping::WorldGrid& grid, const Eigen::Vector2d& goal_m, const Eigen::Vector2d& robot_m) {
  if (!goal_m.allFinite()) requireThat(false, "global planner goal", fmt::format("({}, {})", goal_m.x(), goal_m.y()), "finite");
  if (!robot_m.allFinite()) requireThat(false, "global planner robot", fmt::format("({}, {})", robot_m.x(), robot_m.y()), "finite");
  const mapping::WorldGridOptions& g = grid.options();
  const bool same_geometry = x_min_m_ == g.x_min_m && y_min_m_ == g.y_min_m && cell_m_ == g.cell_m;
  x_min_m_ = g.x_min_m, y_min_m_ = g.y_min_m, cell_m_ = g.cell_m;
  const int cols = grid.cols(), rows = grid.rows();
  // The box: every cell with evidence, the robot and the goal, and the margin around them.
  int lo_i = cols, lo_j = rows, hi_i = -1, hi_j = -1;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      if (grid.logOdds(i, j) == 0.0f) continue;
      lo_i = std::min(lo_i, i), hi_i = std::max(hi_i, i);
      lo_j = std::min(lo_j, j), hi_j = std::max(hi_j, j);
    }
  for (const Eigen::Vector2d& p : {goal_m, robot_m}) {
    const int i = clampedCell(p.x(), x_min_m_, cell_m_, 0, cols - 1), j = clampedCell(p.y(), y_min_m_, cell_m_, 0, rows - 1);
    lo_i = std::min(lo_i, i), hi_i = std::max(hi_i, i);
    lo_j = std::min(lo_j, j), hi_j = std::max(hi_j, j);
  }
  const int margin = static_cast<int>(std::ceil(options_.margin_m / cell_m_));
  const int i0 = std::max(0, lo_i - margin), j0 = std::max(0, lo_j - margin);
  const int box_cols = std::min(cols - 1, hi_i + margin) - i0 + 1, box_rows = std::min(rows - 1, hi_j + margin) - j0 + 1;
  const bool same_box = options_.incremental && have_field_ && same_geometry && i0 == i0_ && j0 == j0_ && box_cols == box_cols_ &&
                        box_rows == box_rows_ && goal_m == goal_m_;
  i0_ = i0, j0_ = j0, box_cols_ = box_cols, box_rows_ = box_rows, goal_m_ = goal_m;

  computeStepCosts(grid, goal_m);
  const int gi = clampedCell(goal_m.x(), x_min_m_, cell_m_, 0, cols - 1), gj = clampedCell(goal_m.y(), y_min_m_, cell_m_, 0, rows - 1);
  const int goal = boxIndex(gi, gj);
  expanded_ = 0;
  repaired_ = same_box && repair(goal);
  if (!repaired_) {
    step_cost_.swap(next_step_cost_);
    searchFromScratch(goal);
  }
  have_field_ = true;
  const auto n = units_.size();
  cost_to_go_.resize(n);
  const float metres_per_unit = static_cast<float>(cell_m_) / kUnitsPerCell;
  for (std::size_t k = 0; k < n; ++k)
    cost_to_go_[k] = units_[k] == kUnreached ? kInf : static_cast<float>(units_[k]) * metres_per_unit;
}

void GlobalPlanner::computeStepCosts(const mapping::WorldGrid& grid, const Eigen::Vector2d& goal_m) {
  const auto n = static_cast<std::size_t>(box_cols_) * static_cast<std::size_t>(box_rows_);
  classes_.resize(n);
  clearance_.assign(n, kInf);
  for (int j = 0; j < box_rows_; ++j)
    for (int i = 0; i < box_cols_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * box_cols_ + i;
      classes_[k] = grid.classOf(i0_ + i, j0_ + j);
      if (classes_[k] == CellClass::kObstacle) clearance_[k] = 0.0f;
    }
  chamfer(clearance_, box_cols_, box_rows_, static_cast<float>(cell_m_));
  next_step_cost_.resize(n);
  // Locals, so that the compiler keeps them in registers (the members could alias the stores).
  const GlobalPlannerOptions o = options_;
  const float* clearance = clearance_.data();
  const CellClass* classes = classes_.data();
  float* cost = next_step_cost_.data();
  float dearest = 1.0f;
  const auto centre = [&](int i, int j) { return Eigen::Vector2d(x_min_m_ + (i + 0.5) * cell_m_, y_min_m_ + (j + 0.5) * cell_m_); };
  for (int j = 0; j < box_rows_; ++j) {
    // Only rows within the goal's radius hold cells near it (the margin keeps the test below exact).
    const bool row_near_goal = std::abs(centre(0, j0_ + j).y() - goal_m.y()) <= o.goal_radius_m + 1e-6;
    for (int i = 0; i < box_cols_; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * box_cols_ + i;
      const double d = clearance[k];
      const bool near_goal = row_near_goal && (centre(i0_ + i, j0_ + j) - goal_m).norm() <= o.goal_radius_m;
      if (d == 0.0 || (d < o.inflation_m && !near_goal)) {
        cost[k] = kInf;
        continue;
      }
      double c = 1.0;
      if (d < o.mask_reach_m && !near_goal) c += o.mask_cost;
      else if (o.near_band_m > 0 && d < o.mask_reach_m + o.near_band_m) {
        c += o.near_weight * std::clamp(1.0 - (d - o.mask_reach_m) / o.near_band_m, 0.0, 1.0);
      }
      if (classes[k] == CellClass::kUnknown) c += o.unknown_cost;
      cost[k] = static_cast<float>(c);
      dearest = std::max(dearest, cost[k]);
    }
  }
  dearest_ = dearest;
}

// An edge costs its length times the mean of its two cells' costs, and a diagonal step may not cut
// the corner of an impassable cell. The costs are counted in whole units of 1/200 cell (rounded up,
// so a route never costs less than its length), which lets a bucket queue (Dial's algorithm: a ring
// of buckets as long as the dearest edge) take the place of a binary heap: every cell is filed and
// taken in constant time.
std::uint32_t GlobalPlanner::edgeUnits(int k, int i, int j, int n8) const {
  const int ni = i + kDi[n8], nj = j + kDj[n8];
  if (ni < 0 || nj < 0 || ni >= box_cols_ || nj >= box_rows_) return kNoEdge;
  const int nk = nj * box_cols_ + ni;
  if (std::isinf(step_cost_[k]) || std::isinf(step_cost_[nk])) return kNoEdge;
  const bool is_diagonal = n8 >= 4;
  if (is_diagonal && (std::isinf(step_cost_[j * box_cols_ + ni]) || std::isinf(step_cost_[nj * box_cols_ + i]))) return kNoEdge;
  return static_cast<std::uint32_t>(std::ceil((is_diagonal ? kDiagonalUnits : kUnitsPerCell) * 0.5f * (step_cost_[k] + step_cost_[nk])));
}

void GlobalPlanner::propagate() {
  if (seeds_.empty()) return;
  std::sort(seeds_.begin(), seeds_.end());
  const auto ring = static_cast<std::uint32_t>(std::ceil(kDiagonalUnits * dearest_)) + 1;
  if (buckets_.size() < ring) buckets_.resize(ring);
  for (auto& b : buckets_) b.clear();
  std::size_t pending = 0, next_seed = 0;
  // d's bucket is slot = d % ring, kept by counting (no division per edge: a step is < ring); with
  // nothing filed, d jumps to the next seed.
  std::uint32_t d = seeds_.front().first, slot = d % ring;
  while (pending > 0 || next_seed < seeds_.size()) {
    if (pending == 0 && seeds_[next_seed].first > d) d = seeds_[next_seed].first, slot = d % ring;
    std::vector<int>& bucket = buckets_[slot];
    for (; next_seed < seeds_.size() && seeds_[next_seed].first == d; ++next_seed, ++pending) bucket.push_back(seeds_[next_seed].second);
    for (std::size_t q = 0; q < bucket.size(); ++q) {  // edges cost >= 1 unit: nothing is filed here meanwhile
      const int k = bucket[q];
      --pending;
      if (units_[k] != d) continue;  // filed again since, nearer
      ++expanded_;
      const int i = k % box_cols_, j = k / box_cols_;
      for (int n8 = 0; n8 < 8; ++n8) {
        const std::uint32_t step = edgeUnits(k, i, j, n8);
        if (step == kNoEdge) continue;
        const int nk = k + kDj[n8] * box_cols_ + kDi[n8];
        if (d + step < units_[nk]) {
          units_[nk] = d + step;
          parent_[nk] = k;
          const std::uint32_t at = slot + step;
          buckets_[at >= ring ? at - ring : at].push_back(nk);
          ++pending;
        }
      }
    }
    bucket.clear();
    ++d, slot = slot + 1 == ring ? 0 : slot + 1;
  }
}

void GlobalPlanner::searchFromScratch(int goal) {
  const std::size_t n = step_cost_.size();
  units_.assign(n, kUnreached);
  parent_.assign(n, -1);
  changed_.clear();
  seeds_.clear();
  if (std::isinf(step_cost_[goal])) return;  // the goal is in an obstacle: nothing reaches it
  units_[goal] = 0;
  seeds_.emplace_back(0, goal);
  propagate();
}

bool GlobalPlanner::repair(int goal) {
  const std::size_t n = next_step_cost_.size();
  changed_.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (next_step_cost_[k] != step_cost_[k]) changed_.push_back(static_cast<int>(k));
  if (changed_.empty()) return true;
  // The cells to search again: those whose cost changed, the cells around them (a diagonal edge
  // past a changed cell's corner changed too), and every cell whose route ran through one of these.
  const std::size_t limit = n / 2;  // beyond this, a search from scratch is cheaper
  invalid_.resize(n, 0);
  invalid_cells_.clear();
  const auto invalidate = [&](int k) {
    if (invalid_[k]) return;
    invalid_[k] = 1;
    invalid_cells_.push_back(k);
  };
  for (const int k : changed_) {
    const int i = k % box_cols_, j = k / box_cols_;
    invalidate(k);
    for (int n8 = 0; n8 < 8; ++n8) {
      const int ni = i + kDi[n8], nj = j + kDj[n8];
      if (ni >= 0 && nj >= 0 && ni < box_cols_ && nj < box_rows_) invalidate(nj * box_cols_ + ni);
    }
  }
  for (std::size_t q = 0; q < invalid_cells_.size() && invalid_cells_.size() <= limit; ++q) {
    const int k = invalid_cells_[q], i = k % box_cols_, j = k / box_cols_;
    for (int n8 = 0; n8 < 8; ++n8) {
      const int ni = i + kDi[n8], nj = j + kDj[n8];
      if (ni < 0 || nj < 0 || ni >= box_cols_ || nj >= box_rows_) continue;
      const int nk = nj * box_cols_ + ni;
      if (parent_[nk] == k) invalidate(nk);
    }
  }
  const bool goal_changed = invalid_[goal] != 0;
  if (goal_changed || invalid_cells_.size() > limit) {
    for (const int k : invalid_cells_) invalid_[k] = 0;
    return false;
  }
  step_cost_.swap(next_step_cost_);
  for (const int k : invalid_cells_) units_[k] = kUnreached, parent_[k] = -1;
  // Each cell searched again starts from its cheapest neighbour that kept its route.
  seeds_.clear();
  for (const int k : invalid_cells_) {
    if (std::isinf(step_cost_[k])) continue;
    const int i = k % box_cols_, j = k / box_cols_;
    std::uint32_t best = kUnreached;
    int from = -1;
    for (int n8 = 0; n8 < 8; ++n8) {
      const std::uint32_t e = edgeUnits(k, i, j, n8);  // edges are symmetric
      if (e == kNoEdge) continue;
      const int nk = k + kDj[n8] * box_cols_ + kDi[n8];
      if (invalid_[nk] || units_[nk] == kUnreached) continue;
      if (units_[nk] + e < best) best = units_[nk] + e, from = nk;
    }
    if (from < 0) continue;
    units_[k] = best, parent_[k] = from;
    seeds_.emplace_back(best, k);
  }
  for (const int k : invalid_cells_) invalid_[k] = 0;
  propagate();
  return true;
}

double GlobalPlanner::cellCost(int i, int j) const {
  return inBox(i, j) ? static_cast<double>(cost_to_go_[boxIndex(i, j)]) : std::numeric_limits<double>::infinity();
}

double GlobalPlanner::costAt(const Eigen::Vector2d& p) const {
  if (cost_to_go_.empty() || !p.allFinite()) return std::numeric_limits<double>::infinity();
  const double fx = (p.x() - x_min_m_) / cell_m_ - 0.5, fy = (p.y() - y_min_m_) / cell_m_ - 0.5;
  if (!(std::abs(fx) < 1e8 && std::abs(fy) < 1e8)) return std::numeric_limits<double>::infinity();
  const int i = static_cast<int>(std::floor(fx)), j = static_cast<int>(std::floor(fy));
  const double c00 = cellCost(i, j), c10 = cellCost(i + 1, j), c01 = cellCost(i, j + 1), c11 = cellCost(i + 1, j + 1);
  if (std::isfinite(c00) && std::isfinite(c10) && std::isfinite(c01) && std::isfinite(c11)) {
    const double tx = fx - i, ty = fy - j;
    return (1 - ty) * ((1 - tx) * c00 + tx * c10) + ty * ((1 - tx) * c01 + tx * c11);
  }
  return cellCost(static_cast<int>(std::floor(fx + 0.5)), static_cast<int>(std::floor(fy + 0.5)));
}

Route GlobalPlanner::routeFrom(const Eigen::Vector2d& p, double reach_m) const {
  Route r;
  if (cost_to_go_.empty() || !p.allFinite()) return r;
  const double fx = (p.x() - x_min_m_) / cell_m_, fy = (p.y() - y_min_m_) / cell_m_;
  if (!(std::abs(fx) < 1e8 && std::abs(fy) < 1e8)) return r;
  const int ci = static_cast<int>(std::floor(fx)), cj = static_cast<int>(std::floor(fy));
  const int reach = static_cast<int>(std::ceil(reach_m / cell_m_));
  // The cheapest cell within reach, counting the way there in a straight line.
  int bi = 0, bj = 0;
  for (int dj = -reach; dj <= reach; ++dj)
    for (int di = -reach; di <= reach; ++di) {
      const double along = std::hypot(di, dj) * cell_m_;
      if (along > reach_m + 1e-9) continue;
      const double c = cellCost(ci + di, cj + dj) + along;
      if (c < r.cost_m) r.cost_m = c, bi = ci + di, bj = cj + dj;
    }
  if (!std::isfinite(r.cost_m)) return r;
  r.reachable = true;
  // Down the cost-to-go: every step to the cheapest neighbour, until the goal (cost 0).
  int i = bi, j = bj;
  for (int steps = 0; steps < box_cols_ * box_rows_; ++steps) {
    r.points_m.emplace_back(x_min_m_ + (i + 0.5) * cell_m_, y_min_m_ + (j + 0.5) * cell_m_);
    const double here = cellCost(i, j);
    if (here <= 0.0) break;
    int ni = i, nj = j;
    double best = here;
    for (int n8 = 0; n8 < 8; ++n8) {
      const double c = cellCost(i + kDi[n8], j + kDj[n8]);
      if (c < best) best = c, ni = i + kDi[n8], nj = j + kDj[n8];
    }
    if (ni == i && nj == j) break;
    i = ni, j = nj;
  }
  return r;
}

}  // namespace stereonav::planning
