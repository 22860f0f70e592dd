#include "stereonav/mapping/world_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stereonav/core/validate.hpp"
#include "stereonav/mapping/clearance.hpp"

namespace stereonav::mapping {

void WorldGridOptions::validate() const {
  requireThat(cell_m >= 0.01 && cell_m <= 1.0, "world_grid.cell_m", cell_m, "in [0.01, 1] m");
  requireThat(x_max_m > x_min_m && y_max_m > y_min_m, "world_grid bounds", fmt::format("[{}, {}] x [{}, {}]", x_min_m, x_max_m, y_min_m, y_max_m),
              "non-empty (max above min)");
  requireThat((x_max_m - x_min_m) * (y_max_m - y_min_m) / (cell_m * cell_m) <= 4e7, "world_grid area",
              (x_max_m - x_min_m) * (y_max_m - y_min_m), "at most 4e7 cells: use larger cells or a smaller area");
  requireThat(hit > 0 && miss < 0 && clamp > 0, "world_grid.hit/miss/clamp", fmt::format("{}/{}/{}", hit, miss, clamp),
              "hit > 0, miss < 0, clamp > 0");
  requireThat(free_threshold < obstacle_threshold, "world_grid.free_threshold", free_threshold,
              "below world_grid.obstacle_threshold");
}

WorldGrid::WorldGrid(const WorldGridOptions& options) : options_(options) {
  options_.validate();
  cols_ = static_cast<int>(std::ceil((options_.x_max_m - options_.x_min_m) / options_.cell_m));
  rows_ = static_cast<int>(std::ceil((options_.y_max_m - options_.y_min_m) / options_.cell_m));
  const auto n = static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_);
  log_odds_.assign(n, 0.0f);
  top_m_.assign(n, 0.0f);
  low_m_.assign(n, 0.0f);
  ground_m_.assign(n, std::numeric_limits<float>::quiet_NaN());
  cause_.assign(n, ObstacleCause::kNone);
  free_bands_.assign(n, 0);
  seen_obstacle_.assign(n, 0);
}

int WorldGrid::cellAt(double x_m, double y_m) const {
  const double fi = std::floor((x_m - options_.x_min_m) / options_.cell_m);
  const double fj = std::floor((y_m - options_.y_min_m) / options_.cell_m);
  if (!(fi >= 0 && fj >= 0 && fi < cols_ && fj < rows_)) return -1;
  return index(static_cast<int>(fi), static_cast<int>(fj));
}

double WorldGrid::freeClearanceM(int i, int j) const { return mapping::freeClearanceM(free_bands_[index(i, j)]); }

float WorldGrid::logOddsAt(double x_m, double y_m) const {
  const int cell = cellAt(x_m, y_m);
  return cell < 0 ? 0.0f : log_odds_[cell];
}

CellClass WorldGrid::classAt(double x_m, double y_m) const {
  const int cell = cellAt(x_m, y_m);
  return cell < 0 ? CellClass::kUnknown : classify(cell);
}

namespace {
// These run every frame: the message is formatted only when the check fails.
void requireFinitePose(const Pose2& p) {
  if (std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad)) return;
  requireThat(false, "world grid pose", fmt::format("({}, {}, {})", p.x_m, p.y_m, p.yaw_rad), "finite");
}
void requireFiniteCamera(const Eigen::Vector3d& c) {
  if (c.allFinite()) return;
  requireThat(false, "camera position", fmt::format("({}, {}, {})", c.x(), c.y(), c.z()), "finite");
}
/// A cell index from a coordinate in cells, clamped to [-1, hi] in double before the conversion, so a
/// pose far outside the grid touches nothing (and converts no out-of-range double).
int clampedIndex(double cells, int hi) { return static_cast<int>(std::clamp(std::floor(cells), -1.0, static_cast<double>(hi))); }

/// The world-frame bounding box of the rectangle [lo, hi] of a pose's level frame.
Eigen::AlignedBox2d worldBox(const PlanarFrame& frame, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  Eigen::AlignedBox2d box;
  for (int corner = 0; corner < 4; ++corner) {
    box.extend(frame.toWorld({(corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y()}));
  }
  return box;
}

/// How far below its highest point an overhang (a table top) is taken to reach at most: less where
/// its lowest point seen is higher (a 4 cm top seen 0.43-0.47 m up).
constexpr double kOverhangBandM = 0.1;

}  // namespace

void WorldGrid::integrate(const TerrainMap& local, const Pose2& robot, const Eigen::Vector3d& camera_level_m) {
  requireFinitePose(robot);
  requireFiniteCamera(camera_level_m);
  const GridGeometry& g = local.geometry;
  const PlanarFrame frame(robot);
  // Every world cell under the window takes the local cell at its centre (inverse mapping: no holes
  // and no double counts when the window is rotated).
  const CellRange under = cellsUnder(worldBox(frame, {g.x_min_m, g.y_min_m},
                                              {g.x_min_m + g.cols * g.cell_m, g.y_min_m + g.rows * g.cell_m}));
  const double cw = options_.cell_m;
  const Eigen::Vector2d camera_world = frame.toWorld(camera_level_m.head<2>());
  // Every world cell that this frame's obstacle cells overlap keeps its evidence: the rotated local
  // cells fall across the world cells differently every frame, and a thin obstacle (a table leg, 5 cm
  // in a 10 cm cell) may land in either of two world cells; the other must not be cleared by the
  // floor beside the leg or by the rays passing it within the same cell.
  markSeenObstacles(local, frame);
  for (int j = under.j0; j <= under.j1; ++j)
    for (int i = under.i0; i <= under.i1; ++i) {
      const double x = options_.x_min_m + (i + 0.5) * cw, y = options_.y_min_m + (j + 0.5) * cw;
      const Eigen::Vector2d p = frame.toLocal({x, y});
      const auto lc = g.cellAt(p.x(), p.y());
      if (!lc) continue;
      const bool obstacle = local.cls[*lc] == CellClass::kObstacle;
      const bool ground_seen = !obstacle && std::isfinite(local.ground_m[*lc]);
      const int cell = index(i, j);
      // The bands seen free above the cell count whether or not its floor is in view (a frame that
      // looks up sees over the near cells, one that looks down sees their floor).
      if (!obstacle && seen_obstacle_[cell] != frame_stamp_) free_bands_[cell] |= local.free_bands[*lc];
      if (!obstacle && !ground_seen) continue;
      if (obstacle) {
        low_m_[cell] = log_odds_[cell] > 0.0f ? std::min(low_m_[cell], local.low_m[*lc]) : local.low_m[*lc];
        log_odds_[cell] = std::min(log_odds_[cell] + options_.hit, options_.clamp);
        top_m_[cell] = std::max(top_m_[cell], local.top_m[*lc]);
        cause_[cell] = local.cause[*lc];
        free_bands_[cell] = 0;  // seen again only from now on: a person who walked away, a moved box
      } else if (seen_obstacle_[cell] != frame_stamp_) {
        // The floor seen under a remembered overhang (a table top) says nothing of the top: a frame
        // tilted down sees the floor and not what is above it. Only a ray through the top clears it.
        if (!(cause_[cell] == ObstacleCause::kOverhang && log_odds_[cell] > 0.0f)) {
          log_odds_[cell] = std::max(log_odds_[cell] + options_.miss, -options_.clamp);
        }
        ground_m_[cell] = local.ground_m[*lc];
        if (!options_.clear_along_rays) continue;
        // The ray from the camera to this ground point passed over the cells between at a height
        // falling from the camera's to the ground's: a remembered obstacle taller than the ray there
        // would have hidden this point, so it is gone.
        const Eigen::Vector2d end(x, y);
        const double length = (end - camera_world).norm();
        const int steps = static_cast<int>(length / (0.5 * cw));
        for (int k = 1; k < steps - 1; ++k) {
          const double t = static_cast<double>(k) / steps;
          const Eigen::Vector2d q = camera_world + t * (end - camera_world);
          const int other = cellAt(q.x(), q.y());
          if (other < 0 || other == cell || log_odds_[other] <= 0.0f) continue;
          if (seen_obstacle_[other] == frame_stamp_) continue;  // seen there now: a grazing ray
          const double ray_height = camera_level_m.z() + t * (local.ground_m[*lc] - camera_level_m.z());
          const double other_ground = std::isfinite(ground_m_[other]) ? ground_m_[other] : local.ground_m[*lc];
          // A standing obstacle hides everything below its top; an overhang only what passes
          // through it, its top 10 cm, and once seen in more than one frame only from its lowest
          // point seen up: a ray under a table top, even 2 cm under it, shows nothing about the top.
          // (Seen once, it may be a person whose lower part the frame did not see.)
          const double above = ray_height - other_ground;
          bool hidden_by_it = above < top_m_[other];
          if (hidden_by_it && cause_[other] == ObstacleCause::kOverhang) {
            const double overhang_from_m = log_odds_[other] > options_.hit
                                               ? std::max<double>(low_m_[other], top_m_[other] - kOverhangBandM)
                                               : top_m_[other] - kOverhangBandM;
            hidden_by_it = above >= overhang_from_m;
          }
          if (hidden_by_it) {
            log_odds_[other] = std::max(log_odds_[other] + options_.miss, -options_.clamp);
          }
        }
      }
    }
}

void WorldGrid::markSeenObstacles(const TerrainMap& local, const PlanarFrame& frame) {
  ++frame_stamp_;
  const GridGeometry& g = local.geometry;
  const Eigen::Vector2d half = Eigen::Vector2d::Constant(0.5 * g.cell_m);
  for (int lc = 0; lc < g.size(); ++lc) {
    if (local.cls[lc] != CellClass::kObstacle) continue;
    // The world cells under the local cell's bounding box: its overlap, generously (the box of a cell
    // turned by 45 degrees touches up to nine). An exact overlap test measured no better (docs/mapping.md).
    const Eigen::Vector2d c = g.centre(lc);
    const CellRange r = cellsUnder(worldBox(frame, c - half, c + half));
    for (int j = r.j0; j <= r.j1; ++j)
      for (int i = r.i0; i <= r.i1; ++i) seen_obstacle_[index(i, j)] = frame_stamp_;
  }
}

WorldGrid::CellRange WorldGrid::cellsUnder(const Eigen::AlignedBox2d& box) const {
  const double cw = options_.cell_m;
  return {std::max(0, clampedIndex((box.min().x() - options_.x_min_m) / cw, cols_)),
          std::max(0, clampedIndex((box.min().y() - options_.y_min_m) / cw, rows_)),
          std::min(cols_ - 1, clampedIndex((box.max().x() - options_.x_min_m) / cw, cols_)),
          std::min(rows_ - 1, clampedIndex((box.max().y() - options_.y_min_m) / cw, rows_))};
}

void WorldGrid::markFootprintFree(const Pose2& robot, double radius_m) {
  requireFinitePose(robot);
  const double cw = options_.cell_m;
  for (double dy = -radius_m; dy <= radius_m + 1e-9; dy += 0.5 * cw)
    for (double dx = -radius_m; dx <= radius_m + 1e-9; dx += 0.5 * cw) {
      if (dx * dx + dy * dy > radius_m * radius_m) continue;
      const int cell = cellAt(robot.x_m + dx, robot.y_m + dy);
      if (cell < 0 || log_odds_[cell] > options_.obstacle_threshold) continue;
      log_odds_[cell] = std::min(log_odds_[cell], options_.free_threshold - 0.1f);
      free_bands_[cell] = 0xFFFF;  // the body stands in it
      if (!std::isfinite(ground_m_[cell])) ground_m_[cell] = 0.0f;  // the ground the robot stands on
    }
}

void WorldGrid::window(const Pose2& robot, const GridGeometry& g, TerrainMap& out) const {
  requireFinitePose(robot);
  out.reset(g);
  const PlanarFrame frame(robot);
  for (int cell = 0; cell < g.size(); ++cell) {
    const Eigen::Vector2d p = frame.toWorld(g.centre(cell));
    const int w = cellAt(p.x(), p.y());
    if (w < 0) continue;
    out.cls[cell] = classify(w);
    if (out.cls[cell] == CellClass::kObstacle) {
      out.cause[cell] = cause_[w];
      out.top_m[cell] = top_m_[w];
      out.low_m[cell] = low_m_[w];
    }
    if (out.cls[cell] == CellClass::kPassable) out.ground_m[cell] = ground_m_[w];
  }
}

void plannableWindow(const WorldGrid& grid, const Pose2& robot, const GridGeometry& geometry, const FrameTransform& level,
                     const ObstacleOptions& options, double body_radius_m, TerrainMap& out,
                     const std::function<void(TerrainMap&)>& before_mask) {
  grid.window(robot, geometry, out);
  if (before_mask) before_mask(out);
  applyRobotMask(options.mask_cells, out);
  if (options.frontiers) {
    markFrontiers(options.frontier_cells, level.camera_level_m.head<2>(),
                  level.camera_to_level.linear().col(2).head<2>().normalized(), out, body_radius_m + 0.5 * out.geometry.cell_m);
  }
}

}  // namespace stereonav::mapping
