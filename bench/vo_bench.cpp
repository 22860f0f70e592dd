// Visual odometry speed. On rendered 640x480 pairs of the default world, head tilted 30 degrees: a
// frame tracked against the keyframe (the usual case) and a new keyframe (corners + sparse stereo).
// On KITTI's real 1226x370 pairs (../shared/data/sequences/kitti_odometry_excerpt_a; skipped with a
// message when absent): the same two, and the excerpt's frames in order (keyframes as they come).
// The back-and-forth benchmarks turn the motion prior off: it would guess the opposite motion.
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/kitti.hpp"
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

vo::VisualOdometryOptions noPrior() {
  vo::VisualOdometryOptions o;
  o.constant_velocity_prior = false;
  return o;
}

/// Frames alternated (back and forth): each is tracked against the other's keyframe.
void backAndForth(benchmark::State& state, StereoFrame (&frames)[2], const geometry::Transform& mount) {
  vo::VisualOdometry odometry(noPrior());
  double t = 0;
  int k = 0, measured = 0;
  for (auto _ : state) {
    frames[k].time_s = t += 0.2;
    measured += odometry.process(frames[k], mount).measured;
    k ^= 1;
  }
  state.counters["measured_share"] = static_cast<double>(measured) / static_cast<double>(state.iterations());
}

void BM_VisualOdometryTrack(benchmark::State& state) {
  TwoViews v;
  backAndForth(state, v.frames, v.mount);
}

void BM_VisualOdometryKeyframe(benchmark::State& state) {
  TwoViews v;
  vo::VisualOdometry odometry;
  for (auto _ : state) {
    odometry.reset();
    benchmark::DoNotOptimize(odometry.process(v.frames[0], v.mount).new_keyframe);
  }
}

/// The KITTI excerpt's pairs, or none (with the reason) when the shared data are absent.
struct Kitti {
  Kitti() {
    const char* env = std::getenv("STEREONAV_SHARED_DATA");
    const std::filesystem::path dir =
        std::filesystem::path(env ? env : STEREONAV_SHARED_DATA_DIR) / "sequences/kitti_odometry_excerpt_a";
    if (!std::filesystem::exists(dir)) {
      missing = "shared data not found: " + dir.string();
      return;
    }
    const io::KittiSequence s = io::openKittiSequence(dir, false);
    for (std::size_t i = 0; i < s.left.size(); ++i)
      frames.push_back(
          StereoFrame{s.times_s[i], io::readGreyImage(s.left[i]), io::readGreyImage(s.right[i]), s.geometry});
    mount.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // KITTI's camera axes in a robot frame at the camera
  }
  std::string missing;
  std::vector<StereoFrame> frames;
  geometry::Transform mount = geometry::Transform::Identity();
};

const Kitti& kitti() {
  static const Kitti k;
  return k;
}

void BM_VisualOdometryKittiTrack(benchmark::State& state) {
  if (!kitti().missing.empty()) return state.SkipWithError(kitti().missing.c_str());
  StereoFrame two[2] = {kitti().frames[0], kitti().frames[1]};
  backAndForth(state, two, kitti().mount);
}

void BM_VisualOdometryKittiKeyframe(benchmark::State& state) {
  if (!kitti().missing.empty()) return state.SkipWithError(kitti().missing.c_str());
  vo::VisualOdometry odometry;
  for (auto _ : state) {
    odometry.reset();
    benchmark::DoNotOptimize(odometry.process(kitti().frames[0], kitti().mount).new_keyframe);
  }
}

void BM_VisualOdometryKittiSequence(benchmark::State& state) {
  if (!kitti().missing.empty()) return state.SkipWithError(kitti().missing.c_str());
  vo::VisualOdometry odometry;
  std::size_t k = 0;
  int keyframes = 0, measured = 0;
  for (auto _ : state) {
    if (k == kitti().frames.size()) {  // the excerpt again, from a fresh start
      odometry.reset();
      k = 0;
    }
    const vo::VisualOdometryResult r = odometry.process(kitti().frames[k++], kitti().mount);
    keyframes += r.new_keyframe;
    measured += r.measured;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["keyframe_share"] = keyframes / n;
  state.counters["measured_share"] = measured / n;
}

}  // namespace

BENCHMARK(BM_VisualOdometryTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisualOdometryKeyframe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisualOdometryKittiTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisualOdometryKittiKeyframe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisualOdometryKittiSequence)->Unit(benchmark::kMillisecond);
