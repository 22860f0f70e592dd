// Simulator speed: one stereo pair (both images + ground-truth disparity and depth) of the default world.
#include <benchmark/benchmark.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/perception/pair_sync.hpp"
#include "stereonav/sim/stereo_renderer.hpp"

namespace {

void BM_RenderStereo(benchmark::State& state) {
  const stereonav::sim::World world = stereonav::sim::loadWorld("room");
  stereonav::sim::StereoCameraModel camera;
  camera.width_px = static_cast<int>(state.range(0));
  camera.height_px = static_cast<int>(state.range(1));
  const stereonav::sim::StereoRenderer renderer(world, camera);
  const stereonav::Pose3 robot{world.start.x_m, world.start.y_m, 0.05, world.start.yaw_rad, 0, 0};
  const auto cam = stereonav::geometry::robotToWorld(robot) *
                   stereonav::geometry::cameraToRobot({}, 0.0, stereonav::degToRad(10));
  std::uint64_t seed = 1;
  stereonav::sim::RenderedStereo out;
  for (auto _ : state) {
    renderer.render(cam, seed++, out);
    benchmark::DoNotOptimize(out.left.data());
  }
}

/// The mission's check that a pair's two images are of one moment (pair_sync.hpp), on the room's
/// start at the mission's 30 degree tilt, 640x480: run on every pair the mission takes after the robot or its head moved.
void BM_PairSyncCheck(benchmark::State& state) {
  const stereonav::sim::World world = stereonav::sim::loadWorld("room");
  const stereonav::sim::StereoRenderer renderer(world, stereonav::sim::StereoCameraModel{});
  const stereonav::Pose3 robot{world.start.x_m, world.start.y_m, 0.05, world.start.yaw_rad, 0, 0};
  const stereonav::sim::RenderedStereo pair =
      renderer.render(stereonav::geometry::robotToWorld(robot) * stereonav::geometry::cameraToRobot({}, 0.0, stereonav::degToRad(30)), 1);
  stereonav::perception::PairSyncCheck check;
  for (auto _ : state) {
    check = stereonav::perception::checkPairSync(pair.left, pair.right);
    benchmark::DoNotOptimize(check.matched);
  }
  state.counters["patches"] = check.patches;
  state.counters["matched"] = check.matched;
}

}  // namespace

BENCHMARK(BM_RenderStereo)->Args({640, 480})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PairSyncCheck)->Unit(benchmark::kMillisecond);
