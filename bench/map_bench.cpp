// Mapping and planning speed: from a 640x480 disparity image of the default world (the robot's own
// matcher on a rendered pair, so with its real holes) to the chosen arc: reprojection and transform
// (eq. 10-12), the local grid, obstacle evaluation and mask, 23 arcs. DESIGN.md budget: 2 ms.
#include <benchmark/benchmark.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/mapping/map_registration.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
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

/// One frame of the default world matched against a world grid that remembers it (fused five times
/// from the true pose), from an estimate 0.15 m off: the search the mission makes every mapped frame.
void BM_MapRegistration(benchmark::State& state) {
  const Scene s = makeScene(640, 480);
  perception::FramePipeline pipe;
  pipe.mapAndPlan(s.disparity, s.geometry, s.level, Eigen::Vector2d(3.0, 0.5));
  const sim::World world = sim::loadWorld("room");
  const Pose2 truth = world.start;
  mapping::WorldGrid grid;
  for (int k = 0; k < 5; ++k) grid.integrate(pipe.terrain(), truth, s.level.camera_level_m);
  const Pose2 estimate{truth.x_m + 0.1, truth.y_m - 0.11, truth.yaw_rad};
  mapping::MapRegistration r;
  for (auto _ : state) {
    r = mapping::registerToMap(grid, pipe.terrain(), estimate, {});
    benchmark::DoNotOptimize(r.offset_m);
  }
  state.counters["cells"] = r.cells;
  state.counters["found"] = r.found ? 1 : 0;
}

}  // namespace

// Arguments: width, height, pixel stride.
BENCHMARK(BM_MapAndPlan)->Args({640, 480, 1})->Args({640, 480, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ArcPlanning)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapRegistration)->Unit(benchmark::kMicrosecond);
