#include "stereonav/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <queue>

namespace stereonav::sim {

std::optional<std::pair<int, int>> TraversabilityGrid::index(double x, double y) const {
  const int i = static_cast<int>(std::floor((x - x_min_m) / cell_m)), j = static_cast<int>(std::floor((y - y_min_m) / cell_m));
  if (!cells.contains(i, j)) return std::nullopt;
  return std::pair{i, j};
}

TrueCell TraversabilityGrid::at(double x, double y) const {
  const auto ij = index(x, y);
  return ij ? static_cast<TrueCell>(cells(ij->first, ij->second)) : TrueCell::kObstacle;
}

namespace {

bool insideFootprint(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - poly[i], q = p - poly[i];
    if (e.x() * q.y() - e.y() * q.x() < 0) return false;  // counter-clockwise polygon: p right of an edge
  }
  return true;
}

/// The lowest underside, above the ground clearance or not, of what stands in the body's height band
/// over `p` (a point inside the world), relative to that clearance [m]; nullopt where nothing does.
std::optional<double> lowestUndersideInBand(const World& w, const RobotGeometry& r, const Eigen::Vector2d& p) {
  const double ground = w.groundHeight(p.x(), p.y());
  const double lo = ground + r.ground_clearance_m, hi = ground + r.body_height_m;
  std::optional<double> lowest;
  const auto take = [&](double bottom_m) { lowest = std::min(lowest.value_or(bottom_m - lo), bottom_m - lo); };
  for (const Solid& s : w.solids) {
    if (s.role != SolidRole::kObstacle || s.bounds.max().z() <= lo || s.bounds.min().z() >= hi) continue;
    if (insideFootprint(s.footprint, p)) take(s.bounds.min().z());
  }
  for (const CylinderSolid& c : w.cylinders)
    if (c.z_top_m > lo && c.z_bottom_m < hi && (c.centre - p).norm() <= c.radius_m) take(c.z_bottom_m);
  return lowest;
}

bool obstacleAt(const World& w, const RobotGeometry& r, const Eigen::Vector2d& p) {
  return !w.inside(p.x(), p.y()) || lowestUndersideInBand(w, r, p).has_value();
}

}  // namespace

bool underLowTop(const World& w, const RobotGeometry& r, const Eigen::Vector2d& p) {
  if (!w.inside(p.x(), p.y())) return false;
  const std::optional<double> underside = lowestUndersideInBand(w, r, p);
  return underside && *underside > 0.0;  // it hangs above the clearance, and nothing reaches lower
}

TraversabilityGrid trueTraversability(const World& w, const RobotGeometry& r, double cell) {
  TraversabilityGrid g;
  g.cell_m = cell;
  g.x_min_m = w.x_min_m;
  g.y_min_m = w.y_min_m;
  const int nx = static_cast<int>(std::ceil((w.x_max_m - w.x_min_m) / cell));
  const int ny = static_cast<int>(std::ceil((w.y_max_m - w.y_min_m) / cell));
  g.cells = Image<std::uint8_t>(nx, ny, 0);
  g.ground_height = ImageF32(nx, ny, 0.0f);
  const double e = 1e-6;  // keep the corner samples inside the cell
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x0 = w.x_min_m + i * cell, y0 = w.y_min_m + j * cell;
      const Eigen::Vector2d samples[5] = {{x0 + 0.5 * cell, y0 + 0.5 * cell}, {x0 + e, y0 + e}, {x0 + cell - e, y0 + e},
                                          {x0 + e, y0 + cell - e}, {x0 + cell - e, y0 + cell - e}};
      bool blocked = false;
      double lo = 1e9, hi = -1e9;
      for (const auto& p : samples) {
        blocked |= obstacleAt(w, r, p);
        const double h = w.groundHeight(p.x(), p.y());
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
      // A step within the cell taller than the clearance (a sill too high, a ramp's side).
      blocked |= hi - lo > r.ground_clearance_m;
      g.cells(i, j) = static_cast<std::uint8_t>(blocked ? TrueCell::kObstacle : TrueCell::kFree);
      g.ground_height(i, j) = static_cast<float>(w.groundHeight(samples[0].x(), samples[0].y()));
    }
  return g;
}

std::optional<double> shortestPathLength(const World& w, const RobotGeometry& r) {
  const double cell = 0.05;
  const TraversabilityGrid g = trueTraversability(w, r, cell);
  // Inflate by the footprint's half diagonal: the robot's centre must stay this far from obstacles.
  const double radius = 0.5 * std::hypot(r.body_length_m, r.body_width_m);
  const int k = static_cast<int>(std::ceil(radius / cell));
  const int nx = g.cells.width(), ny = g.cells.height();
  Image<std::uint8_t> free(nx, ny, 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (g.cells(i, j) == 0) continue;
      for (int dj = -k; dj <= k; ++dj)
        for (int di = -k; di <= k; ++di)
          if (free.contains(i + di, j + dj) && (di * di + dj * dj) * cell * cell <= radius * radius) free(i + di, j + dj) = 0;
    }
  const auto s = g.index(w.start.x_m, w.start.y_m), t = g.index(w.goal.x(), w.goal.y());
  if (!s || !t || !free(s->first, s->second) || !free(t->first, t->second)) return std::nullopt;
  // Dijkstra on the 8-connected grid.
  std::vector<double> dist(static_cast<std::size_t>(nx) * ny, 1e300);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int start = s->second * nx + s->first, goal = t->second * nx + t->first;
  dist[static_cast<std::size_t>(start)] = 0;
  open.push({0, start});
  while (!open.empty()) {
    const auto [d, at] = open.top();
    open.pop();
    if (at == goal) return d;
    if (d > dist[static_cast<std::size_t>(at)]) continue;
    const int i = at % nx, j = at / nx;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if ((!di && !dj) || !free.contains(i + di, j + dj) || !free(i + di, j + dj)) continue;
        const double nd = d + cell * std::hypot(di, dj);
        const int n = (j + dj) * nx + i + di;
        if (nd < dist[static_cast<std::size_t>(n)]) {
          dist[static_cast<std::size_t>(n)] = nd;
          open.push({nd, n});
        }
      }
  }
  return std::nullopt;
}

bool goalReachable(const World& w, const RobotGeometry& r) { return shortestPathLength(w, r).has_value(); }

}  // namespace stereonav::sim
