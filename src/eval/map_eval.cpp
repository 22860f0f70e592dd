#include "stereonav/eval/map_eval.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/core/statistics.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/stereo/evaluation.hpp"

namespace stereonav::eval {

using mission::renderView;
using mission::SimView;
using mission::viewFrom;

void MapEvalOptions::validate() const {
  if (poses < 1 || seeds < 1) throw Error(fmt::format("--poses {} / --seeds {}: both must be >= 1", poses, seeds));
  pipeline.validate();
}

namespace {

/// Points of a cell between two heights (from its 1 cm histogram).
int bandPoints(const mapping::LocalGrid& grid, int cell, double lo_m, double hi_m) {
  const std::uint16_t* h = grid.histogram(cell);
  int n = 0;
  for (int b = 0; b < mapping::kHistogramBins; ++b) {
    const double centre = mapping::kHistogramFloorM + (b + 0.5) * mapping::kHistogramBinM;
    if (centre > lo_m && centre < hi_m) n += h[b];
  }
  return n;
}

/// A random pose where the robot's body is clear of obstacles (the footprint's half diagonal), any heading.
Pose2 randomFreePose(const sim::World& w, const sim::TraversabilityGrid& truth, Rng& rng) {
  const double r = 0.25;
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const Pose2 p{rng.uniform(w.x_min_m + r, w.x_max_m - r), rng.uniform(w.y_min_m + r, w.y_max_m - r),
                  rng.uniform(-M_PI, M_PI)};
    bool clear = true;
    for (double dx = -r; dx <= r + 1e-9 && clear; dx += 0.05)
      for (double dy = -r; dy <= r + 1e-9 && clear; dy += 0.05)
        if (dx * dx + dy * dy <= r * r) clear = truth.at(p.x_m + dx, p.y_m + dy) == sim::TrueCell::kFree;
    if (clear) return p;
  }
  throw Error(fmt::format("world '{}' has no free place for the robot", w.name));
}

}  // namespace

MapTally evaluateMapWorld(const std::string& name, const MapEvalOptions& a) {
  const sim::World world = sim::loadWorld(name);
  const sim::TraversabilityGrid truth = sim::trueTraversability(world, sim::RobotGeometry{}, a.pipeline.window.cell_m);
  const sim::TraversabilityGrid truth_fine = sim::trueTraversability(world, sim::RobotGeometry{}, 0.05);
  const sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
  perception::FramePipeline pipe(a.pipeline);
  mapping::LocalGrid seen(a.pipeline.window.geometry());  // the ground truth's points: what the camera saw
  mapping::LocalGrid seen_left(a.pipeline.window.geometry());
  DisparityImage stereo_truth;
  const mapping::GridGeometry& g = seen.geometry();
  const double c = truth.cell_m;
  const double wheel_radius_m = sim::RobotGeometry{}.wheel_radius_m;
  auto trueObstacleNear = [&](const Eigen::Vector2d& p) {
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (truth.at(p.x() + di * c, p.y() + dj * c) == sim::TrueCell::kObstacle) return true;
    return false;
  };
  const std::uint16_t required_bands = a.pipeline.requiredBodyBands();
  MapTally t;
  sim::RenderedStereo r;
  for (int s = 0; s < a.seeds; ++s) {
    const std::uint64_t seed = a.first_seed + static_cast<std::uint64_t>(s);
    Rng rng(seed * 7919 + 17);
    for (int k = 0; k < a.poses; ++k) {
      const Pose2 where = randomFreePose(world, truth_fine, rng);
      const SimView view = viewFrom(world, where, degToRad(rng.uniform(-a.max_pan_deg, a.max_pan_deg)), degToRad(a.tilt_deg));
      renderView(renderer, view, seed * 1000 + static_cast<std::uint64_t>(k), r);
      const mapping::FrameTransform level = view.level();
      pipe.process(r.left, r.right, r.geometry, level, Eigen::Vector2d(3.0, 0.0));
      // What the camera saw: the true points the stereo pair sees, i.e. the left view's, less those the
      // right camera does not (beyond its image's left edge, or hidden behind something nearer), which
      // no matcher can triangulate. The left view alone is kept for comparison (the `_left_view` keys).
      seen_left.clear();
      seen_left.addDisparity(r.disparity, r.geometry, level);
      const ImageU8 in_right = stereo::visibleInRight(r.disparity);
      stereo_truth = r.disparity;
      for (std::size_t px = 0; px < stereo_truth.size(); ++px)
        if (in_right.data()[px] == 0) stereo_truth.data()[px] = std::numeric_limits<float>::quiet_NaN();
      seen.clear();
      seen.addDisparity(stereo_truth, r.geometry, level);
      const mapping::TerrainMap& m = pipe.terrain();
      const PlanarFrame frame(view.robot.planar());
      ++t.frames;
      const auto& times = pipe.times();
      t.time_sum += times;
      for (int cell = 0; cell < g.size(); ++cell) {
        const Eigen::Vector2d l = g.centre(cell);
        if (l.x() < 0.0 || l.x() > a.pipeline.window.range_m) continue;  // within the range ahead
        const Eigen::Vector2d p = frame.toWorld(l);
        if (!world.inside(p.x(), p.y())) continue;
        mapping::CellClass cls = m.cls[cell];
        // The clearance rule, as the world grid applies it: floor seen under bands never seen free is
        // not Passable.
        if (required_bands != 0 && cls == mapping::CellClass::kPassable &&
            (m.free_bands[static_cast<std::size_t>(cell)] & required_bands) != required_bands)
          cls = mapping::CellClass::kUnknown;
        ++t.cells;
        t.unknown += cls == mapping::CellClass::kUnknown;
        const bool by_obstacle = cls == mapping::CellClass::kObstacle || cls == mapping::CellClass::kBlocked;
        const bool impassable = by_obstacle || cls == mapping::CellClass::kFrontier;
        const bool true_obstacle = truth.at(p.x(), p.y()) == sim::TrueCell::kObstacle;
        // An obstacle cell counts only where the camera saw the obstacle itself: some of the ground
        // truth's points in the cell lie in the body's height band. From afar, the floor under a low
        // table top is in view while the top is not; no frame could map that cell.
        auto sawObstacle = [&](const mapping::LocalGrid& points) {
          if (points.count(cell) < a.pipeline.obstacles.min_points) return false;
          const auto [ti, tj] = *truth.index(p.x(), p.y());
          const double ground = truth.ground_height(ti, tj) - (view.robot.z_m - wheel_radius_m);
          return bandPoints(points, cell, ground + a.pipeline.obstacles.step_limit_m, ground + a.pipeline.obstacles.overhang_limit_m) >= 3;
        };
        if (true_obstacle && sawObstacle(seen_left)) {
          ++t.obstacles_left_view;
          t.found_left_view += impassable;
        }
        if (seen.count(cell) < a.pipeline.obstacles.min_points) continue;  // the camera did not see it
        ++t.visible;
        t.visible_unknown += cls == mapping::CellClass::kUnknown;
        if (true_obstacle) {
          // A low top's cell counts whether or not its top was in view: the floor under it was.
          const bool low_top = sim::underLowTop(world, sim::RobotGeometry{}, p);
          const bool saw = sawObstacle(seen);
          if (!saw && !low_top) continue;
          ++t.obstacles;
          if (low_top) {
            ++t.low_tops;
            t.low_tops_found += impassable;
            t.low_tops_passable += cls == mapping::CellClass::kPassable;
            t.low_tops_unseen += !saw;
            t.low_tops_unseen_found += !saw && impassable;
          }
          if (!impassable) {
            t.miss_rows.push_back(fmt::format("{},{},{},{:.3f},{:.3f},{:.2f},{:.1f},{:.2f},{:.2f},{:.2f},{:.2f},{},{}\n", name, seed, k,
                                              where.x_m, where.y_m, radToDeg(where.yaw_rad), radToDeg(view.pan_rad), p.x(), p.y(),
                                              l.x(), l.y(), mapping::toString(cls), seen.count(cell)));
          }
          t.found += impassable;
          t.found_obstacle += by_obstacle;
          t.missed_as_passable += cls == mapping::CellClass::kPassable;
          t.found_exact += cls == mapping::CellClass::kObstacle;
        } else if (cls != mapping::CellClass::kUnknown) {
          ++t.free;
          const bool obstacle = cls == mapping::CellClass::kObstacle;
          t.false_exact += obstacle;
          t.false_obstacles += obstacle && !trueObstacleNear(p);
        }
      }
    }
  }
  return t;
}

std::string mapTallyJson(const MapTally& t) {
  const perception::StageTimes mean = t.time_sum.per(static_cast<double>(t.frames));
  const Interval recall_ci = wilsonInterval(t.found, t.obstacles);
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.5f}", v) : std::string("null"); };
  return fmt::format(
      "{{\"frames\": {}, \"obstacle_recall\": {}, \"obstacle_recall_ci95\": [{}, {}], \"obstacle_cells_missed\": {}, "
      "\"false_obstacle_rate\": {}, \"unknown_share\": {}, "
      "\"obstacle_recall_by_obstacle_evidence\": {}, \"obstacle_missed_as_passable\": {}, "
      "\"obstacle_recall_left_view\": {}, \"obstacle_cells_left_view\": {}, \"obstacle_recall_exact_cell\": {}, \"false_obstacle_rate_exact_cell\": {}, \"unknown_share_of_visible\": {}, "
      "\"obstacle_cells\": {}, \"free_cells\": {}, \"cells\": {}, \"obstacle_recall_tops_in_view\": {}, "
      "\"low_top_cells\": {}, \"low_top_cells_top_unseen\": {}, \"low_top_recall\": {}, \"low_top_missed_as_passable\": {}, "
      "\"mean_ms\": {{\"match\": {}, \"grid\": {}, \"evaluate\": {}, \"plan\": {}}}}}",
      t.frames, num(t.recall()), num(recall_ci.lo), num(recall_ci.hi), t.misses(), num(t.falseRate()), num(t.unknownShare()), num(MapTally::ratio(t.found_obstacle, t.obstacles)),
      num(MapTally::ratio(t.missed_as_passable, t.obstacles)),
      num(MapTally::ratio(t.found_left_view, t.obstacles_left_view)), t.obstacles_left_view, num(MapTally::ratio(t.found_exact, t.obstacles)),
      num(MapTally::ratio(t.false_exact, t.free)), num(MapTally::ratio(t.visible_unknown, t.visible)), t.obstacles, t.free,
      t.cells, num(t.recallTopsInView()), t.low_tops, t.low_tops_unseen, num(MapTally::ratio(t.low_tops_found, t.low_tops)),
      num(MapTally::ratio(t.low_tops_passable, t.low_tops)), num(mean.match_ms), num(mean.grid_ms), num(mean.evaluate_ms), num(mean.plan_ms));
}

void writeMapEvalReport(const std::filesystem::path& dir, const MapTally& total,
                        const std::vector<std::pair<std::string, MapTally>>& per_world) {
  std::string worlds;
  for (const auto& [name, t] : per_world) worlds += fmt::format("{}{}: {}", worlds.empty() ? "" : ", ", io::jsonString(name), mapTallyJson(t));
  std::string json = mapTallyJson(total);
  json.pop_back();
  json += fmt::format(", \"per_world\": {{{}}}}}\n", worlds);
  io::ensureDirectory(dir);
  io::writeFileAtomically(dir / "summary.json", json);
  std::string misses = "world,seed,pose,robot_x,robot_y,robot_yaw_deg,pan_deg,cell_x,cell_y,forward_m,left_m,class,points\n";
  for (const auto& row : total.miss_rows) misses += row;
  io::writeFileAtomically(dir / "misses.csv", misses);
}

}  // namespace stereonav::eval
