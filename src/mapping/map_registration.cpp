#include "stereonav/mapping/map_registration.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "stereonav/core/validate.hpp"

namespace stereonav::mapping {

void MapRegistrationOptions::validate() const {
  requireThat(search_m > 0 && search_m <= 2.0, "map_registration.search_m", search_m, "in (0, 2] m");
  requireThat(step_m > 0 && step_m <= search_m, "map_registration.step_m", step_m, "in (0, search_m]");
  requireThat(search_m / step_m <= 40, "map_registration.step_m", step_m, "at least search_m / 40");
  requireThat(search_rad >= 0 && search_rad <= 0.2, "map_registration.search_rad", search_rad, "in [0, 0.2] rad");
  requireThat(step_rad > 0 && search_rad / step_rad <= 10, "map_registration.step_rad", step_rad,
              "> 0 and at least search_rad / 10");
  requireThat(min_cells >= 3, "map_registration.min_cells", min_cells, ">= 3");
  requireThat(max_cells >= min_cells && max_cells <= 5000, "map_registration.max_cells", max_cells,
              "in [min_cells, 5000]");
  requireThat(floor_weight >= 0 && floor_weight <= 10, "map_registration.floor_weight", floor_weight, "in [0, 10]");
  requireThat(settled_log_odds > 0, "map_registration.settled_log_odds", settled_log_odds, "> 0");
  for (const auto& [name, v] : {std::pair{"map_registration.min_matched_share", min_matched_share},
                                {"map_registration.min_gain_share", min_gain_share},
                                {"map_registration.near_best_share", near_best_share}}) {
    requireThat(v >= 0 && v <= 1, name, v, "in [0, 1]");
  }
  requireThat(min_sigma_m > 0 && min_sigma_m < 1, "map_registration.min_sigma_m", min_sigma_m, "in (0, 1) m");
}

namespace {

/// The world grid's obstacle evidence around the robot, copied once per frame: each cell's log-odds
/// over `settled`, clamped to [0, 1], read between cell centres by bilinear interpolation (so that
/// offsets finer than a cell score differently).
class EvidencePatch {
 public:
  EvidencePatch(const WorldGrid& grid, const Eigen::Vector2d& centre_m, double reach_m, float settled) {
    const WorldGridOptions& g = grid.options();
    cell_m_ = g.cell_m;
    origin_m_ = {g.x_min_m, g.y_min_m};
    i0_ = static_cast<int>(std::floor((centre_m.x() - reach_m - g.x_min_m) / cell_m_));
    j0_ = static_cast<int>(std::floor((centre_m.y() - reach_m - g.y_min_m) / cell_m_));
    cols_ = rows_ = static_cast<int>(std::ceil(2 * reach_m / cell_m_)) + 2;
    values_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), 0.0f);
    for (int b = 0; b < rows_; ++b)
      for (int a = 0; a < cols_; ++a) {
        const int i = i0_ + a, j = j0_ + b;
        if (i < 0 || j < 0 || i >= grid.cols() || j >= grid.rows()) continue;
        values_[static_cast<std::size_t>(b * cols_ + a)] = std::clamp(grid.logOdds(i, j) / settled, 0.0f, 1.0f);
      }
  }
  /// A world point in the patch's cell coordinates (cell centres at integers).
  Eigen::Vector2d toCells(const Eigen::Vector2d& p_m) const {
    return {(p_m.x() - origin_m_.x()) / cell_m_ - 0.5 - i0_, (p_m.y() - origin_m_.y()) / cell_m_ - 0.5 - j0_};
  }
  float sample(double fx, double fy) const {
    const double ax = std::floor(fx), ay = std::floor(fy);
    if (!(ax >= 0 && ay >= 0 && ax < cols_ - 1 && ay < rows_ - 1)) return 0.0f;
    const int a = static_cast<int>(ax), b = static_cast<int>(ay);
    const float wx = static_cast<float>(fx - ax), wy = static_cast<float>(fy - ay);
    const float* r0 = values_.data() + static_cast<std::size_t>(b * cols_ + a);
    const float* r1 = r0 + cols_;
    return (1 - wy) * ((1 - wx) * r0[0] + wx * r0[1]) + wy * ((1 - wx) * r1[0] + wx * r1[1]);
  }
  double cellM() const { return cell_m_; }

 private:
  double cell_m_ = 0.1;
  Eigen::Vector2d origin_m_;
  int i0_ = 0, j0_ = 0, cols_ = 0, rows_ = 0;
  std::vector<float> values_;
};

/// At most `n` of `all`, evenly spread over it (all when there are fewer).
std::vector<Eigen::Vector2d> evenlyPicked(const std::vector<Eigen::Vector2d>& all, int n) {
  if (static_cast<int>(all.size()) <= n) return all;
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) out.push_back(all[static_cast<std::size_t>(k) * all.size() / static_cast<std::size_t>(n)]);
  return out;
}

/// The vertex of the parabola through (-1, a), (0, b), (1, c), within half a step; 0 when flat.
double parabolaPeak(double a, double b, double c) {
  const double denominator = a - 2 * b + c;
  if (denominator >= -1e-9) return 0.0;
  return std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5);
}

}  // namespace

MapRegistration registerToMap(const WorldGrid& grid, const TerrainMap& frame, const Pose2& robot,
                              const MapRegistrationOptions& o) {
  MapRegistration out;
  if (!(std::isfinite(robot.x_m) && std::isfinite(robot.y_m) && std::isfinite(robot.yaw_rad))) {
    out.why = "the estimate is not finite";
    return out;
  }
  // The frame's own obstacles: cells with points (an inferred one, behind a hole in the disparity, is
  // placed no better than a cell or two).
  const GridGeometry& g = frame.geometry;
  std::vector<Eigen::Vector2d> seen, free;
  for (int c = 0; c < g.size(); ++c) {
    if (frame.cls[c] == CellClass::kObstacle && !inferred(frame.cause[c])) seen.push_back(g.centre(c));
    if (frame.cls[c] == CellClass::kPassable) free.push_back(g.centre(c));
  }
  if (static_cast<int>(seen.size()) < o.min_cells) {
    out.why = "too few obstacle cells in view";
    return out;
  }
  const std::vector<Eigen::Vector2d> cells = evenlyPicked(seen, o.max_cells);
  // The floor seen free counts against an offset that lays it on remembered obstacles: a frame sees an
  // obstacle's near face, the map holds all of it, and without the floor in front the face would
  // score as well slid into the obstacle as in its place.
  const std::vector<Eigen::Vector2d> floor_cells = evenlyPicked(free, o.max_cells);
  const int n = static_cast<int>(cells.size());
  out.cells = n;

  // Far outside the grid (a wild estimate) there is nothing to match, and the patch's cell indices
  // would not fit an int.
  const WorldGridOptions& bounds = grid.options();
  if (!(robot.x_m > bounds.x_min_m - 100 && robot.x_m < bounds.x_max_m + 100 && robot.y_m > bounds.y_min_m - 100 &&
        robot.y_m < bounds.y_max_m + 100)) {
    out.why = "the map does not know what the frame sees";
    return out;
  }
  double reach = 0;
  for (const Eigen::Vector2d& c : cells) reach = std::max(reach, c.norm());
  for (const Eigen::Vector2d& c : floor_cells) reach = std::max(reach, c.norm());
  const Eigen::Vector2d position(robot.x_m, robot.y_m);
  const EvidencePatch patch(grid, position, reach + o.search_m + 2 * grid.options().cell_m, o.settled_log_odds);

  const int nxy = static_cast<int>(std::lround(o.search_m / o.step_m));
  const int nth = static_cast<int>(std::lround(o.search_rad / o.step_rad));
  const int side = 2 * nxy + 1;
  const double step_cells = o.step_m / patch.cellM();
  std::vector<double> score(static_cast<std::size_t>((2 * nth + 1) * side * side), 0.0);
  auto at = [&](int t, int ix, int iy) -> double& {
    return score[static_cast<std::size_t>(((t + nth) * side + (iy + nxy)) * side + (ix + nxy))];
  };
  std::vector<Eigen::Vector2d> placed(cells.size()), placed_floor(floor_cells.size());
  for (int t = -nth; t <= nth; ++t) {
    const PlanarFrame at_heading(Pose2{robot.x_m, robot.y_m, robot.yaw_rad + t * o.step_rad});
    for (std::size_t k = 0; k < cells.size(); ++k) placed[k] = patch.toCells(at_heading.toWorld(cells[k]));
    for (std::size_t k = 0; k < floor_cells.size(); ++k) placed_floor[k] = patch.toCells(at_heading.toWorld(floor_cells[k]));
    for (int iy = -nxy; iy <= nxy; ++iy)
      for (int ix = -nxy; ix <= nxy; ++ix) {
        double s = 0;
        const double dx = ix * step_cells, dy = iy * step_cells;
        for (const Eigen::Vector2d& p : placed) s += patch.sample(p.x() + dx, p.y() + dy);
        for (const Eigen::Vector2d& p : placed_floor) s -= o.floor_weight * patch.sample(p.x() + dx, p.y() + dy);
        at(t, ix, iy) = s;
      }
  }
  // The best offset; among equal scores the one nearest the estimate (the scan order is fixed).
  int bt = 0, bx = 0, by = 0;
  for (int t = -nth; t <= nth; ++t)
    for (int iy = -nxy; iy <= nxy; ++iy)
      for (int ix = -nxy; ix <= nxy; ++ix) {
        const double s = at(t, ix, iy), best = at(bt, bx, by);
        if (s > best + 1e-9 || (s > best - 1e-9 && ix * ix + iy * iy + t * t < bx * bx + by * by + bt * bt)) {
          bt = t, bx = ix, by = iy;
        }
      }
  out.matched_at_estimate = at(0, 0, 0);
  out.matched_at_best = at(bt, bx, by);
  out.yaw_offset_rad = bt * o.step_rad;
  if (out.matched_at_best < o.min_matched_share * n) {
    out.why = "the map does not know what the frame sees";
    return out;
  }
  if (out.matched_at_best - out.matched_at_estimate < std::max(1.0, o.min_gain_share * n)) {
    out.why = "the estimate agrees with the map";
    return out;
  }
  if (std::abs(bx) == nxy || std::abs(by) == nxy) {
    out.why = "the best match is at the search's edge";
    return out;
  }
  const double fx = parabolaPeak(at(bt, bx - 1, by), at(bt, bx, by), at(bt, bx + 1, by));
  const double fy = parabolaPeak(at(bt, bx, by - 1), at(bt, bx, by), at(bt, bx, by + 1));
  out.offset_m = {(bx + fx) * o.step_m, (by + fy) * o.step_m};
  // How well the best is pinned down: the spread of the offsets (at its heading) that score nearly
  // as well. Along a plain wall they line up, and the fix says little along it.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum2 = Eigen::Matrix2d::Zero();
  int near = 0;
  const double floor = out.matched_at_best - o.near_best_share * n;
  for (int iy = -nxy; iy <= nxy; ++iy)
    for (int ix = -nxy; ix <= nxy; ++ix) {
      if (at(bt, ix, iy) < floor) continue;
      const Eigen::Vector2d d(ix * o.step_m, iy * o.step_m);
      sum += d;
      sum2 += d * d.transpose();
      ++near;
    }
  const Eigen::Vector2d mean = sum / near;
  out.covariance_m2 = sum2 / near - mean * mean.transpose() + Eigen::Matrix2d::Identity() * (o.min_sigma_m * o.min_sigma_m);
  out.found = true;
  return out;
}

}  // namespace stereonav::mapping
