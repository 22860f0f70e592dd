#include "stereonav/mapping/terrain_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "stereonav/core/validate.hpp"

namespace stereonav::mapping {

std::string_view toString(CellClass c) {
  switch (c) {
    case CellClass::kUnknown: return "unknown";
    case CellClass::kPassable: return "passable";
    case CellClass::kObstacle: return "obstacle";
    case CellClass::kBlocked: return "blocked";
    case CellClass::kFrontier: return "frontier";
  }
  return "?";
}

std::string_view toString(ObstacleCause c) {
  switch (c) {
    case ObstacleCause::kNone: return "none";
    case ObstacleCause::kSlope: return "slope";
    case ObstacleCause::kStep: return "step";
    case ObstacleCause::kOverhang: return "overhang";
    case ObstacleCause::kObstacle: return "obstacle";
    case ObstacleCause::kHidden: return "hidden";
    case ObstacleCause::kNear: return "near";
  }
  return "?";
}

void ObstacleOptions::validate() const {
  requireThat(slope_limit_deg > 0 && slope_limit_deg < 90, "obstacle.slope_limit_deg", slope_limit_deg, "in (0, 90)");
  requireThat(step_limit_m >= 0 && step_limit_m < 1.0, "obstacle.step_limit_m", step_limit_m, "in [0, 1) m");
  requireThat(overhang_limit_m > step_limit_m && overhang_limit_m <= 3.0, "obstacle.overhang_limit_m", overhang_limit_m,
              fmt::format("above obstacle.step_limit_m ({}) and at most 3 m: the low limit must lie below the high one",
                          step_limit_m));
  requireThat(overhang_gap_m >= 0, "obstacle.overhang_gap_m", overhang_gap_m, ">= 0");
  requireThat(min_points >= 1, "obstacle.min_points", min_points, ">= 1");
  requireInRange("obstacle.min_coverage", min_coverage, 0.0, 1.0);
  requireThat(obstacle_min_points >= 1, "obstacle.obstacle_min_points", obstacle_min_points, ">= 1");
  requireInRange("obstacle.obstacle_min_fraction", obstacle_min_fraction, 0.0, 1.0);
  requireInRange("obstacle.ground_min_fraction", ground_min_fraction, 0.0, 0.5);
  requireInRange("obstacle.noise_k_sigma", noise_k_sigma, 0.0, 10.0);
  requireThat(mask_cells >= 1 && mask_cells % 2 == 1 && mask_cells <= 21, "obstacle.mask_cells", mask_cells,
              "odd, in [1, 21] (the robot's width in cells)");
  requireInRange("obstacle.occluder_min_columns", occluder_min_columns, 0, 10000);
  requireThat(frontier_cells >= 1 && frontier_cells % 2 == 1 && frontier_cells <= 21, "obstacle.frontier_cells",
              frontier_cells, "odd, in [1, 21]");
}

void TerrainMap::reset(const GridGeometry& g) {
  geometry = g;
  const auto n = static_cast<std::size_t>(g.size());
  cls.assign(n, CellClass::kUnknown);
  cause.assign(n, ObstacleCause::kNone);
  ground_m.assign(n, std::numeric_limits<float>::quiet_NaN());
  top_m.assign(n, 0.0f);
  low_m.assign(n, 0.0f);
  blocked_by.assign(n, -1);
  free_bands.assign(n, std::uint16_t{0xFFFF});
}

ObstacleCause TerrainMap::impassableCause(int cell) const {
  if (cls[cell] == CellClass::kObstacle) return cause[cell];
  if (cls[cell] == CellClass::kBlocked && blocked_by[cell] >= 0) return cause[blocked_by[cell]];
  return ObstacleCause::kNone;
}

int TerrainMap::countOf(CellClass c) const { return static_cast<int>(std::count(cls.begin(), cls.end(), c)); }

namespace {

constexpr double binCentre(int b) { return kHistogramFloorM + (b + 0.5) * kHistogramBinM; }
constexpr int binOf(double h) {
  return std::clamp(static_cast<int>(std::floor((h - kHistogramFloorM) / kHistogramBinM)), 0, kHistogramBins - 1);
}

struct CellReading {
  bool has_data = false;
  float ground_m = 0;
  float band_top_m = 0;   ///< highest obstacle-band point above the ground
  float band_low_m = 0;   ///< lowest obstacle-band point above the ground
  bool band_obstacle = false;
  double sigma_m = 0;
};

/// Ground and obstacle band of one cell from its height histogram.
CellReading readCell(const LocalGrid& grid, int cell, const ObstacleOptions& o) {
  CellReading r;
  const int total = grid.count(cell);
  if (total < o.min_points) return r;
  if (const auto& noise = grid.noise(); noise && o.min_coverage > 0) {
    const Eigen::Vector2d centre = grid.geometry().centre(cell);
    const double range = std::max((centre - noise->camera_level_m.head<2>()).norm(), 0.3);
    const double fc = noise->focal_px * grid.geometry().cell_m;
    const double expected = fc * fc * std::max(noise->camera_level_m.z(), 0.1) / (range * range * range);
    if (total < o.min_coverage * expected) return r;
  }
  r.has_data = true;
  const std::uint16_t* h = grid.histogram(cell);
  // The ground: a low quantile (robust to a few stray points below it), refined as the mean of the
  // 3 cm above it.
  const int quantile = std::max(2, static_cast<int>(std::ceil(o.ground_min_fraction * total)));
  int b = 0;
  for (int acc = 0; b < kHistogramBins - 1; ++b) {
    acc += h[b];
    if (acc >= quantile) break;
  }
  double sum = 0, n = 0;
  for (int k = b; k < std::min(b + 3, kHistogramBins); ++k) {
    sum += h[k] * binCentre(k);
    n += h[k];
  }
  r.ground_m = static_cast<float>(n > 0 ? sum / n : binCentre(b));
  if (const auto& noise = grid.noise()) {
    const Eigen::Vector2d c = grid.geometry().centre(cell);
    r.sigma_m = noise->heightSigmaAt(c.x(), c.y());
  }
  // The obstacle band: above the climbable step, below the overhang limit.
  const double lo = r.ground_m + o.step_limit_m + o.noise_k_sigma * r.sigma_m;
  const double hi = r.ground_m + o.overhang_limit_m;
  int band = 0, low_bin = -1, top_bin = -1;
  for (int k = binOf(lo) + 1; k < kHistogramBins && binCentre(k) < hi; ++k) {
    if (h[k] == 0) continue;
    band += h[k];
    if (low_bin < 0) low_bin = k;
    top_bin = k;
  }
  const int needed = std::max(o.obstacle_min_points, static_cast<int>(std::ceil(o.obstacle_min_fraction * total)));
  r.band_obstacle = band >= needed;
  if (r.band_obstacle) {
    r.band_low_m = static_cast<float>(binCentre(low_bin) - r.ground_m);
    r.band_top_m = static_cast<float>(binCentre(top_bin) - r.ground_m);
  }
  return r;
}

struct Reference {
  double x_m = 0, ground_m = 0, sigma_m = 0;
};

/// eq. 13 with the noise widening: a rise of `dh_m` (absolute) over `run_m` that is above the
/// climbable step and steeper than the slope limit, both by more than `noise_m`.
bool tooSteep(double dh_m, double noise_m, double run_m, const ObstacleOptions& o, double tan_limit) {
  return dh_m > o.step_limit_m + noise_m && std::max(dh_m - noise_m, 0.0) > tan_limit * run_m;
}

/// Beyond the paper: eq. 13's scan runs along the rows (X, away from the robot), so an edge parallel
/// to them, such as a ramp's side seen from its foot, is crossed by no row, and the robot could drive
/// off it. The same test across the rows: of two Passable cells side by side (j, j + 1) whose grounds
/// differ by more than the climbable step (noise-widened) and more steeply than the slope limit over
/// the cell between their centres, the higher is a step. Decided on the row scan's classes, so one
/// step does not spread.
void markStepsAcrossRows(const LocalGrid& grid, const ObstacleOptions& o, TerrainMap& out) {
  const GridGeometry& g = out.geometry;
  const double tan_limit = std::tan(o.slope_limit_deg * std::numbers::pi / 180.0);
  auto sigmaAt = [&](int cell) {
    const Eigen::Vector2d c = g.centre(cell);
    return grid.noise() ? grid.noise()->heightSigmaAt(c.x(), c.y()) : 0.0;
  };
  std::vector<int> higher;
  for (int j = 0; j + 1 < g.rows; ++j)
    for (int i = 0; i < g.cols; ++i) {
      const int a = g.index(i, j), b = g.index(i, j + 1);
      if (out.cls[a] != CellClass::kPassable || out.cls[b] != CellClass::kPassable) continue;
      const double dh = static_cast<double>(out.ground_m[a]) - out.ground_m[b];
      if (!tooSteep(std::abs(dh), o.noise_k_sigma * std::hypot(sigmaAt(a), sigmaAt(b)), g.cell_m, o, tan_limit)) continue;
      const int cell = dh > 0 ? a : b;
      higher.push_back(cell);
      out.top_m[cell] = std::max(out.top_m[cell], static_cast<float>(std::abs(dh)));
    }
  for (const int cell : higher) {
    out.cls[cell] = CellClass::kObstacle;
    out.cause[cell] = ObstacleCause::kStep;
  }
}

}  // namespace

void evaluateObstacles(const LocalGrid& grid, const ObstacleOptions& o, TerrainMap& out) {
  o.validate();
  const GridGeometry& g = grid.geometry();
  out.reset(g);
  const double tan_limit = std::tan(o.slope_limit_deg * std::numbers::pi / 180.0);
  // Step 1: the scan order. Along each row, from the robot outwards (forward, then backward), each
  // cell is compared with the last drivable cells nearer the robot; the robot's own ground starts it.
  const int i0 = std::clamp(static_cast<int>(std::floor(-g.x_min_m / g.cell_m)), 0, g.cols - 1);
  auto scan = [&](int j, int i_begin, int i_end, int step) {
    Reference ref1{0.0, 0.0, 0.0};
    std::optional<Reference> ref2;
    for (int i = i_begin; i != i_end; i += step) {
      const int cell = g.index(i, j);
      const CellReading r = readCell(grid, cell, o);
      if (!r.has_data) continue;  // step 5: Unknown
      out.ground_m[cell] = r.ground_m;
      const double x = g.centre(i, j).x();
      // Step 2: obstacle evaluation (§IV.A).
      ObstacleCause cause = ObstacleCause::kNone;
      if (r.band_obstacle) {
        cause = r.band_low_m > o.overhang_gap_m + o.step_limit_m ? ObstacleCause::kOverhang : ObstacleCause::kObstacle;
        out.top_m[cell] = r.band_top_m;
        out.low_m[cell] = r.band_low_m;
      } else {
        // eq. 13, slope = atan(dh / w), against the last drivable cell and the one before it: a
        // single step below the climbable height passes (a sill), a steady rise steeper than the
        // limit does not (a ramp too steep), and a rise above the step over one cell is a step.
        auto steeperThan = [&](const Reference& ref, ObstacleCause& why) {
          const double dh = std::abs(r.ground_m - ref.ground_m);
          const double run = std::max(std::abs(x - ref.x_m), 0.5 * g.cell_m);
          if (!tooSteep(dh, o.noise_k_sigma * std::hypot(r.sigma_m, ref.sigma_m), run, o, tan_limit)) return false;
          why = dh > run ? ObstacleCause::kStep : ObstacleCause::kSlope;  // steeper than 45 degrees: a step
          return true;
        };
        if (!steeperThan(ref1, cause) && ref2) steeperThan(*ref2, cause);
        if (cause != ObstacleCause::kNone) out.top_m[cell] = static_cast<float>(std::abs(r.ground_m - ref1.ground_m));
      }
      if (cause != ObstacleCause::kNone) {
        out.cls[cell] = CellClass::kObstacle;
        out.cause[cell] = cause;
      } else {
        out.cls[cell] = CellClass::kPassable;
        ref2 = ref1;
        ref1 = Reference{x, r.ground_m, r.sigma_m};
      }
    }
  };
  for (int j = 0; j < g.rows; ++j) {
    scan(j, i0, g.cols, +1);
    scan(j, i0 - 1, -1, -1);
  }
  if (o.steps_across_rows) markStepsAcrossRows(grid, o, out);
  // Beyond the paper: what hides the floor is there even where the matcher found nothing on it.
  if (o.occluder_min_columns > 0) {
    for (int cell = 0; cell < g.size(); ++cell) {
      if (out.cls[cell] == CellClass::kObstacle || grid.occluders(cell) < o.occluder_min_columns) continue;
      out.cls[cell] = CellClass::kObstacle;
      out.cause[cell] = 2 * grid.nearOccluders(cell) >= grid.occluders(cell) ? ObstacleCause::kNear : ObstacleCause::kHidden;
    }
  }
}

void applyRobotMask(int mask_cells, TerrainMap& map) {
  requireThat(mask_cells >= 1 && mask_cells % 2 == 1, "obstacle.mask_cells", mask_cells, "odd and >= 1");
  const GridGeometry& g = map.geometry;
  const int r = mask_cells / 2;
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.cols; ++i) {
      const int cell = g.index(i, j);
      if (map.cls[cell] != CellClass::kObstacle) continue;
      for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
          if (!g.contains(i + di, j + dj)) continue;
          const int other = g.index(i + di, j + dj);
          // Step 4: Passable_flag = last AND new; once cleared it stays cleared.
          if (map.cls[other] == CellClass::kObstacle || map.cls[other] == CellClass::kBlocked) continue;
          map.cls[other] = CellClass::kBlocked;
          map.blocked_by[other] = cell;
        }
    }
}

void markFrontiers(int cells, const Eigen::Vector2d& viewpoint, const Eigen::Vector2d& view_direction, TerrainMap& map,
                   double own_radius_m) {
  const GridGeometry& g = map.geometry;
  const int r = cells / 2;
  const double margin = 0.5 * g.cell_m;
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.cols; ++i) {
      const int cell = g.index(i, j);
      if (map.cls[cell] != CellClass::kPassable || g.centre(i, j).norm() < own_radius_m) continue;
      const double range = (g.centre(i, j) - viewpoint).norm();
      for (int dj = -r; dj <= r && map.cls[cell] == CellClass::kPassable; ++dj)
        for (int di = -r; di <= r; ++di) {
          if (!g.contains(i + di, j + dj)) continue;
          const int other = g.index(i + di, j + dj);
          const Eigen::Vector2d to_other = g.centre(other) - viewpoint;
          if (map.cls[other] != CellClass::kUnknown || to_other.norm() < range + margin || to_other.dot(view_direction) <= 0) {
            continue;
          }
          map.cls[cell] = CellClass::kFrontier;
          map.blocked_by[cell] = other;
          break;
        }
    }
}

void buildTerrainMap(const LocalGrid& grid, const ObstacleOptions& options, TerrainMap& out) {
  evaluateObstacles(grid, options, out);
  applyRobotMask(options.mask_cells, out);
  if (!options.frontiers) return;
  const Eigen::Vector2d viewpoint = grid.noise() ? Eigen::Vector2d(grid.noise()->camera_level_m.head<2>())
                                                 : Eigen::Vector2d::Zero();
  const Eigen::Vector2d direction = grid.noise() ? grid.noise()->view_direction : Eigen::Vector2d::UnitX();
  markFrontiers(options.frontier_cells, viewpoint, direction, out);
}

}  // namespace stereonav::mapping
