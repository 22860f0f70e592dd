// Visual odometry speed on rendered 640x480 pairs of the default world, head tilted 30 degrees:
// a frame tracked against the keyframe (the usual case), and a new keyframe (corners + sparse stereo).
#include <benchmark/benchmark.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/vo/visual_odometry.hpp"

namespace {

using namespace stereonav;

struct TwoViews {
  TwoViews() {
    const sim::World world = sim::loadWorld("room");
    const sim::StereoRenderer renderer(world, sim::StereoCameraModel{});
    for (int k = 0; k < 2; ++k) {
      const Pose3 robot{world.start.x_m, world.start.y_m, 0.05, world.start.yaw_rad + degToRad(3.0 * k), 0, 0};
      const sim::RenderedStereo r = renderer.render(geometry::robotToWorld(robot) * mount, 1 + k);
      frames[k] = StereoFrame{0.0, r.left, r.right, r.geometry};
    }
  }
  geometry::Transform mount = geometry::cameraToRobot({}, 0.0, degToRad(30));
  StereoFrame frames[2];
};

void BM_VisualOdometryTrack(benchmark::State& state) {
  TwoViews v;
  vo::VisualOdometry odometry;
  double t = 0;
  int k = 0, measured = 0;
  for (auto _ : state) {
    v.frames[k].time_s = t += 0.2;
    const vo::VisualOdometryResult r = odometry.process(v.frames[k], v.mount);  // back and forth by 3 degrees
    measured += r.measured;
    k ^= 1;
  }
  state.counters["measured_share"] = static_cast<double>(measured) / static_cast<double>(state.iterations());
}

void BM_VisualOdometryKeyframe(benchmark::State& state) {
  TwoViews v;
  vo::VisualOdometry odometry;
  for (auto _ : state) {
    odometry.reset();
    benchmark::DoNotOptimize(odometry.process(v.frames[0], v.mount).new_keyframe);
  }
}

}  // namespace

BENCHMARK(BM_VisualOdometryTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisualOdometryKeyframe)->Unit(benchmark::kMillisecond);
