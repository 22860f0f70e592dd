// stereonav map-eval: local grids from rendered frames against the simulator's true traversability.
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "commands.hpp"
#include "map_setup.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/core/statistics.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/stereo/evaluation.hpp"

namespace stereonav::app {
namespace {

struct EvalArgs {
  std::vector<std::string> worlds;
  int poses = 8, seeds = 3;
  std::uint64_t first_seed = 1;
  double tilt_deg = 30, max_pan_deg = 30;
  std::string out;
  perception::FramePipelineOptions pipeline;
};

/// Cell counts over the window's cells within range ahead and inside the world.
struct Tally {
  long frames = 0, cells = 0, unknown = 0, visible = 0, visible_unknown = 0;
  long obstacles = 0, found = 0, found_obstacle = 0, found_exact = 0;  ///< visible true obstacle cells; made
                                                                     ///< impassable; by obstacle evidence; marked Obstacle
  long missed_as_passable = 0;  ///< visible true obstacle cells the map calls Passable (the dangerous misses)
  long obstacles_left_view = 0, found_left_view = 0;  ///< the same with "visible" in the left view alone
  long free = 0, false_obstacles = 0, false_exact = 0;  ///< visible known free cells; Obstacle with no true obstacle near; at all
  perception::StageTimes time_sum;
  std::vector<std::string> miss_rows;  ///< misses.csv: one row per missed cell
  void add(const Tally& o) {
    miss_rows.insert(miss_rows.end(), o.miss_rows.begin(), o.miss_rows.end());
    frames += o.frames, cells += o.cells, unknown += o.unknown, visible += o.visible, visible_unknown += o.visible_unknown;
    obstacles += o.obstacles, found += o.found, found_obstacle += o.found_obstacle, found_exact += o.found_exact;
    missed_as_passable += o.missed_as_passable, obstacles_left_view += o.obstacles_left_view,
    found_left_view += o.found_left_view, free += o.free, false_obstacles += o.false_obstacles, false_exact += o.false_exact;
    time_sum += o.time_sum;
  }
  static double ratio(long a, long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : NAN; }
  double recall() const { return ratio(found, obstacles); }
  long misses() const { return obstacles - found; }
  double falseRate() const { return ratio(false_obstacles, free); }
  double unknownShare() const { return ratio(unknown, cells); }
};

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

Tally evaluateWorld(const std::string& name, const EvalArgs& a) {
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
  Tally t;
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
        const mapping::CellClass cls = m.cls[cell];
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
          if (!sawObstacle(seen)) continue;
          ++t.obstacles;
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

std::string tallyJson(const Tally& t) {
  const perception::StageTimes mean = t.time_sum.per(static_cast<double>(t.frames));
  const Interval recall_ci = wilsonInterval(t.found, t.obstacles);
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.5f}", v) : std::string("null"); };
  return fmt::format(
      "{{\"frames\": {}, \"obstacle_recall\": {}, \"obstacle_recall_ci95\": [{}, {}], \"obstacle_cells_missed\": {}, "
      "\"false_obstacle_rate\": {}, \"unknown_share\": {}, "
      "\"obstacle_recall_by_obstacle_evidence\": {}, \"obstacle_missed_as_passable\": {}, "
      "\"obstacle_recall_left_view\": {}, \"obstacle_cells_left_view\": {}, \"obstacle_recall_exact_cell\": {}, \"false_obstacle_rate_exact_cell\": {}, \"unknown_share_of_visible\": {}, "
      "\"obstacle_cells\": {}, \"free_cells\": {}, \"cells\": {}, \"mean_ms\": {{\"match\": {}, \"grid\": {}, "
      "\"evaluate\": {}, \"plan\": {}}}}}",
      t.frames, num(t.recall()), num(recall_ci.lo), num(recall_ci.hi), t.misses(), num(t.falseRate()), num(t.unknownShare()), num(Tally::ratio(t.found_obstacle, t.obstacles)),
      num(Tally::ratio(t.missed_as_passable, t.obstacles)),
      num(Tally::ratio(t.found_left_view, t.obstacles_left_view)), t.obstacles_left_view, num(Tally::ratio(t.found_exact, t.obstacles)),
      num(Tally::ratio(t.false_exact, t.free)), num(Tally::ratio(t.visible_unknown, t.visible)), t.obstacles, t.free,
      t.cells, num(mean.match_ms), num(mean.grid_ms), num(mean.evaluate_ms), num(mean.plan_ms));
}

void runMapEval(EvalArgs a) {
  if (a.worlds.empty()) a.worlds = {"room", "corridor", "table_ramp", "ferrous"};
  if (a.poses < 1 || a.seeds < 1) throw Error(fmt::format("--poses {} / --seeds {}: both must be >= 1", a.poses, a.seeds));
  a.pipeline.validate();
  for (const auto& w : a.worlds) (void)sim::loadWorld(w);  // every world readable before the long part
  fmt::print("{} poses x {} seeds per world, tilt {:.0f} deg, pan within +-{:.0f} deg, cells of {:.0f} cm within {:.1f} m ahead\n",
             a.poses, a.seeds, a.tilt_deg, a.max_pan_deg, 100 * a.pipeline.window.cell_m, a.pipeline.window.range_m);
  fmt::print("{:<12} {:>6} {:>9} {:>7} {:>11} {:>9} {:>9} {:>9} {:>10} {:>10} {:>11} {:>8}\n", "world", "frames", "recall", "misses",
             "recall-obst", "missed", "false", "unknown", "recall=1c", "false=1c", "recall-left", "ms/frame");
  Tally total;
  std::string per_world;
  auto line = [](const std::string& name, const Tally& t) {
    fmt::print("{:<12} {:>6} {:>9.4f} {:>7} {:>11.4f} {:>9.4f} {:>9.4f} {:>9.3f} {:>10.4f} {:>10.4f} {:>11.4f} {:>8.1f}\n", name,
               t.frames, t.recall(), fmt::format("{}/{}", t.misses(), t.obstacles), Tally::ratio(t.found_obstacle, t.obstacles),
               Tally::ratio(t.missed_as_passable, t.obstacles), t.falseRate(), t.unknownShare(), Tally::ratio(t.found_exact, t.obstacles),
               Tally::ratio(t.false_exact, t.free), Tally::ratio(t.found_left_view, t.obstacles_left_view), t.time_sum.total() / t.frames);
  };
  for (const auto& w : a.worlds) {
    const Tally t = evaluateWorld(w, a);
    line(w, t);
    total.add(t);
    per_world += fmt::format("{}{}: {}", per_world.empty() ? "" : ", ", io::jsonString(w), tallyJson(t));
  }
  line("all", total);
  fmt::print("visible: the stereo pair sees the cell's true points (the left view's, less those the right camera cannot see);\n"
             "recall: visible true-obstacle cells the map makes impassable (Obstacle, an obstacle's robot mask, or a frontier);\n"
             "recall-obst: by obstacle evidence only (Obstacle or its mask); missed: called Passable (the rest are Unknown);\n"
             "false: known free cells marked Obstacle with no true obstacle within one cell; '=1c': the same cell only;\n"
             "recall-left: recall with 'visible' taken from the left view alone (cells the right camera cannot see count);\n"
             "misses: visible obstacle cells not made impassable / all (summary.json: a 95 % Wilson interval, which\n"
             "treats cells as independent; they are not quite, frames overlap, so the real uncertainty is wider)\n");
  if (!a.out.empty()) {
    const std::filesystem::path dir(a.out);
    io::ensureDirectory(dir);
    std::string json = tallyJson(total);
    json.pop_back();
    json += fmt::format(", \"per_world\": {{{}}}}}\n", per_world);
    io::writeFileAtomically(dir / "summary.json", json);
    std::string misses = "world,seed,pose,robot_x,robot_y,robot_yaw_deg,pan_deg,cell_x,cell_y,forward_m,left_m,class,points\n";
    for (const auto& row : total.miss_rows) misses += row;
    io::writeFileAtomically(dir / "misses.csv", misses);
    fmt::print("wrote {}/{{summary.json,misses.csv}}\n", a.out);
  }
}

}  // namespace

void registerMapEval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("map-eval", "local grids of rendered frames vs the true traversability (§III.C, §IV.A)");
  cmd->add_option("--world", a->worlds, "world(s) to evaluate (default: the four shipped ones); repeatable");
  cmd->add_option("--poses", a->poses, "random free poses per seed and world")->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "seeds (pose draws and sensor noise)")->capture_default_str();
  cmd->add_option("--first-seed", a->first_seed, "the first seed")->capture_default_str();
  cmd->add_option("--tilt", a->tilt_deg, "head tilt [deg]")->capture_default_str();
  cmd->add_option("--max-pan", a->max_pan_deg, "head pan drawn within +- this [deg]")->capture_default_str();
  cmd->add_option("--out", a->out, "write DIR/summary.json and DIR/misses.csv (the obstacle cells missed)");
  addPipelineFlags(*cmd, a->pipeline);
  cmd->callback([a] { runMapEval(*a); });
}

}  // namespace stereonav::app
