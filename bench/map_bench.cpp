// Mapping and planning speed: from a 640x480 disparity image of the default world (the robot's own
// matcher on a rendered pair, so with its real holes) to the chosen arc: reprojection and transform
// (eq. 10-12), the local grid, obstacle evaluation and mask, 23 arcs. DESIGN.md budget: 2 ms.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/mapping/clearance.hpp"
#include "stereonav/mapping/map_registration.hpp"
#include "stereonav/mapping/moving_tracker.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/planning/global_planner.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/stereo_renderer.hpp"

namespace {

using namespace stereonav;

struct Scene {
  DisparityImage disparity;
  RectifiedGeometry geometry;
  mapping::FrameTransform level;
};

Scene makeScene(int width, int height) {
  const sim::World world = sim::loadWorld("room");
  sim::StereoCameraModel camera;
  camera.width_px = width;
  camera.height_px = height;
  const Pose3 robot = sim::poseOnTerrain(world, sim::RobotGeometry{}, world.start);
  const double tilt = degToRad(30);
  const sim::RenderedStereo r = sim::StereoRenderer(world, camera).render(
      geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, tilt), 1);
  stereo::StereoMatcher matcher(perception::robotMatcher());
  return Scene{matcher.compute(r.left, r.right), r.geometry, mapping::cameraToLevel({}, 0.0, tilt, 0, 0, 0.05)};
}

void BM_MapAndPlan(benchmark::State& state) {
  const Scene s = makeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  perception::FramePipelineOptions o;
  o.pixel_stride = static_cast<int>(state.range(2));
  perception::FramePipeline pipe(o);
  for (auto _ : state) {
    pipe.mapAndPlan(s.disparity, s.geometry, s.level, Eigen::Vector2d(3.0, 0.5));
    benchmark::DoNotOptimize(pipe.plan().chosen);
  }
  state.counters["grid_ms"] = pipe.times().grid_ms;
  state.counters["evaluate_ms"] = pipe.times().evaluate_ms;
  state.counters["plan_ms"] = pipe.times().plan_ms;
}

/// Which height bands above each of the window's cells the frame saw free (clearance.hpp): part of
/// BM_MapAndPlan's evaluation stage.
void BM_ObserveClearance(benchmark::State& state) {
  const Scene s = makeScene(640, 480);
  perception::FramePipeline pipe;
  pipe.mapAndPlan(s.disparity, s.geometry, s.level, Eigen::Vector2d(3.0, 0.5));
  mapping::TerrainMap map = pipe.terrain();
  std::vector<float> scratch;
  for (auto _ : state) {
    mapping::observeClearance(s.disparity, s.geometry, s.level, pipe.options().obstacles, 0.25, map, scratch);
    benchmark::DoNotOptimize(map.free_bands.data());
  }
}

void BM_ArcPlanning(benchmark::State& state) {
  const Scene s = makeScene(640, 480);
  perception::FramePipeline pipe;
  pipe.mapAndPlan(s.disparity, s.geometry, s.level, Eigen::Vector2d(3.0, 0.5));
  const mapping::TerrainMap map = pipe.terrain();
  planning::Plan plan;
  for (auto _ : state) {
    pipe.planner().plan(map, Eigen::Vector2d(3.0, 0.5), plan);
    benchmark::DoNotOptimize(plan.chosen);
  }
}

/// A frame of the default world (pipe's terrain) and a world grid that has fused it five times from
/// the room's start.
struct RememberedFrame {
  Scene scene = makeScene(640, 480);
  perception::FramePipeline pipe;
  Pose2 robot = sim::loadWorld("room").start;
  mapping::WorldGrid grid;
  RememberedFrame() {
    pipe.mapAndPlan(scene.disparity, scene.geometry, scene.level, Eigen::Vector2d(3.0, 0.5));
    for (int k = 0; k < 5; ++k) grid.integrate(pipe.terrain(), robot, scene.level.camera_level_m);
  }
};

/// The moving-obstacle tracker's work per mapped frame (moving_tracker.hpp): a frame of the default
/// world over a world grid that has seen it free five times, with two people (0.4 m blobs) standing
/// on the floor, tracked from frame to frame and stamped into the window.
void BM_MovingTracker(benchmark::State& state) {
  const RememberedFrame f;
  const Pose2 robot = f.robot;
  const mapping::WorldGrid& grid = f.grid;
  mapping::TerrainMap local = f.pipe.terrain();
  int people_cells = 0;
  for (int cell = 0; cell < local.geometry.size(); ++cell) {
    const Eigen::Vector2d c = local.geometry.centre(cell);
    const bool person = (c - Eigen::Vector2d(1.5, 0.4)).norm() < 0.2 || (c - Eigen::Vector2d(2.2, -0.6)).norm() < 0.2;
    if (!person || local.cls[cell] != mapping::CellClass::kPassable) continue;
    local.cls[cell] = mapping::CellClass::kObstacle;
    local.cause[cell] = mapping::ObstacleCause::kObstacle;
    ++people_cells;
  }
  mapping::MovingTrackerOptions on;
  on.enabled = true;
  mapping::MovingTracker tracker(on);
  mapping::TerrainMap window = local;
  double time_s = 0;
  for (auto _ : state) {
    time_s += 0.5;
    tracker.update(time_s, local, robot, grid);
    tracker.stampInto(time_s, robot, 0.35, window);
    benchmark::DoNotOptimize(window.cls.data());
  }
  state.counters["tracks"] = static_cast<double>(tracker.tracks().size());
  state.counters["people_cells"] = people_cells;
}

/// One frame of the default world matched against a world grid that remembers it (fused five times
/// from the true pose), from an estimate 0.15 m off: the search the mission makes every mapped frame.
void BM_MapRegistration(benchmark::State& state) {
  const RememberedFrame f;
  const Pose2 truth = f.robot;
  const mapping::WorldGrid& grid = f.grid;
  const perception::FramePipeline& pipe = f.pipe;
  const Pose2 estimate{truth.x_m + 0.1, truth.y_m - 0.11, truth.yaw_rad};
  mapping::MapRegistration r;
  for (auto _ : state) {
    r = mapping::registerToMap(grid, pipe.terrain(), estimate, {});
    benchmark::DoNotOptimize(r.offset_m);
  }
  state.counters["cells"] = r.cells;
  state.counters["found"] = r.found ? 1 : 0;
}

/// A world grid of 20 x 20 m (200 x 200 cells), all of it seen: floor with walls of rooms every
/// 4 m (a doorway in each) and pillars 1 m apart; `extra_obstacle` (a cell index, or -1) is one more
/// obstacle cell.
mapping::WorldGrid roomsGrid(int extra_obstacle = -1) {
  mapping::WorldGridOptions o;
  o.clear_along_rays = false;
  mapping::WorldGrid grid(o);
  const int n = grid.cols();
  mapping::TerrainMap local;
  local.reset(mapping::GridGeometry{o.cell_m, o.x_min_m, o.y_min_m, n, grid.rows()});
  for (int j = 0; j < grid.rows(); ++j)
    for (int i = 0; i < n; ++i) {
      const int k = local.geometry.index(i, j);
      const bool wall = (i % 40 == 20 && j % 40 > 8) || (j % 40 == 20 && i % 40 > 8);
      const auto near_wall = [](int c) { return c % 40 >= 15 && c % 40 <= 25; };
      const bool box = (i % 10 == 5 && j % 10 == 5 && !near_wall(i) && !near_wall(j) && std::min(i, j) > 5 &&
                        std::max(i, j) < n - 6) ||  // pillars 1 m apart, none at the walls, the start or the goal
                       k == extra_obstacle;
      local.cls[k] = wall || box ? mapping::CellClass::kObstacle : mapping::CellClass::kPassable;
      local.cause[k] = wall || box ? mapping::ObstacleCause::kObstacle : mapping::ObstacleCause::kNone;
      local.ground_m[k] = 0.0f;
      local.top_m[k] = wall || box ? 0.8f : 0.0f;
    }
  grid.integrate(local, Pose2{}, Eigen::Vector3d(0, 0, 0.5));
  return grid;
}

const Eigen::Vector2d kPlanStart(-9.45, -9.45), kPlanGoal(7.55, 7.55);  // the corner room beyond the goal is closed by the grid edge

/// The global planner searching from scratch on roomsGrid, start and goal near opposite corners.
void BM_GlobalPlanFromScratch(benchmark::State& state) {
  const mapping::WorldGrid grid = roomsGrid();
  planning::GlobalPlannerOptions o;
  o.incremental = false;
  planning::GlobalPlanner planner(o);
  planner.plan(grid, kPlanGoal, kPlanStart);
  if (!planner.routeFrom(kPlanStart).reachable) {
    state.SkipWithError("the benchmark's grid has no route from start to goal");
    return;
  }
  double cost = 0;
  for (auto _ : state) {
    planner.plan(grid, kPlanGoal, kPlanStart);
    cost = planner.routeFrom(kPlanStart).cost_m;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["cells"] = planner.cellsSearched();
  state.counters["expanded"] = planner.cellsExpanded();
  state.counters["route_m"] = cost;
}

/// The search every pace (issue 19: map + plan within 2 ms): the same grid with one cell changed
/// between plans, as a pace's map changes. The cell is an obstacle appearing on the floor and
/// going again, at 16 places spread over the grid (a fixed sequence), so the repair's cost is
/// averaged over where a change falls: near the goal it reroutes much of the field, near the robot little.
void BM_GlobalPlan(benchmark::State& state) {
  const mapping::WorldGrid base = roomsGrid();
  std::vector<mapping::WorldGrid> changed;
  std::uint32_t lcg = 7u;
  while (changed.size() < 16) {
    lcg = lcg * 1664525u + 1013904223u;
    const int i = static_cast<int>((lcg >> 8) % 200u), j = static_cast<int>((lcg >> 20) % 200u);
    if (base.classOf(i, j) != mapping::CellClass::kPassable) continue;
    changed.push_back(roomsGrid(j * base.cols() + i));
    if (changed.back().classOf(i, j) != mapping::CellClass::kObstacle) {
      state.SkipWithError("the benchmark's changed cell is not an obstacle");
      return;
    }
  }
  planning::GlobalPlanner planner;
  planner.plan(base, kPlanGoal, kPlanStart);
  if (!planner.routeFrom(kPlanStart).reachable) {
    state.SkipWithError("the benchmark's grid has no route from start to goal");
    return;
  }
  double cost = 0, expanded = 0, repairs = 0, plans = 0;
  std::size_t pace = 0;
  for (auto _ : state) {
    const mapping::WorldGrid& grid = pace % 2 == 0 ? changed[(pace / 2) % changed.size()] : base;
    ++pace;
    planner.plan(grid, kPlanGoal, kPlanStart);
    cost = planner.routeFrom(kPlanStart).cost_m;
    benchmark::DoNotOptimize(cost);
    expanded += planner.cellsExpanded(), repairs += planner.lastPlanWasRepair() ? 1 : 0, ++plans;
  }
  state.counters["cells"] = planner.cellsSearched();
  state.counters["expanded"] = expanded / plans;
  state.counters["repaired"] = repairs / plans;
  state.counters["route_m"] = cost;
}

}  // namespace

// Arguments: width, height, pixel stride.
BENCHMARK(BM_MapAndPlan)->Args({640, 480, 1})->Args({640, 480, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObserveClearance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArcPlanning)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MovingTracker)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapRegistration)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_GlobalPlanFromScratch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlobalPlan)->Unit(benchmark::kMillisecond);
