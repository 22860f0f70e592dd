// Stereo matching speed: stereonav's SAD matcher (the fastest kernel of this build, and the portable
// one) against cv::StereoBM on the same textured pair
// with identical settings (block 9, x-Sobel cap 31, texture 10, uniqueness 15; the *Robust variants
// add the LR check 1 px and speckle removal 100 / 2 px to both), single thread unless the name
// says otherwise. Semi-global matching: stereonav's SgmMatcher (its defaults: census 5x5, 4 paths;
// and 8) against cv::StereoSGBM (MODE_SGBM_3WAY, its fastest mode, and MODE_SGBM; block 5,
// P1 = 8 * 5^2, P2 = 32 * 5^2, the rest at OpenCV's defaults); peak_MB is the memory each touches.
#include <map>
#include <tuple>

#include <benchmark/benchmark.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "stereonav/io/image_io.hpp"
#include "peak_memory.hpp"
#include "stereonav/stereo/sad_matcher.hpp"
#include "stereonav/stereo/sgm_matcher.hpp"
#include "stereonav/sim/synthetic_stereo.hpp"

namespace {

using stereonav::sim::SyntheticStereo;

/// A slanted textured plane spanning most of the range, with a nearer box-like step.
const SyntheticStereo& texturedPair(int w, int h, int num_disp) {
  static std::map<std::tuple<int, int, int>, SyntheticStereo> cache;
  auto key = std::make_tuple(w, h, num_disp);
  auto it = cache.find(key);
  if (it == cache.end()) {
    const double lo = 0.1 * num_disp, hi = 0.7 * num_disp;
    std::vector<stereonav::sim::DisparityStrip> strips = {
        {0, 1e9, lo, (hi - lo) / w, 0.0},
        {0.45 * w, 0.7 * w, 0.9 * num_disp, 0.0, 0.0},
    };
    it = cache.emplace(key, stereonav::sim::makeShiftedTexturePair(w, h, strips, 42, 3.0, 1.0)).first;
  }
  return it->second;
}

stereonav::stereo::SadMatcherOptions options(int num_disp, int threads, bool robust,
                                             stereonav::stereo::MatcherKernel kernel) {
  stereonav::stereo::SadMatcherOptions o;
  o.kernel = kernel;
  o.num_disparities = num_disp;
  o.block_size = 9;
  o.threads = threads;
  if (robust) o.makeRobust();
  return o;
}

void runSad(benchmark::State& state, int threads, bool robust,
            stereonav::stereo::MatcherKernel kernel = stereonav::stereo::MatcherKernel::kAuto) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int nd = static_cast<int>(state.range(2));
  const SyntheticStereo& pair = texturedPair(w, h, nd);
  stereonav::stereo::SadMatcher matcher(options(nd, threads, robust, kernel));
  stereonav::DisparityImage disparity;
  for (auto _ : state) {
    matcher.compute(pair.left, pair.right, disparity);
    benchmark::DoNotOptimize(disparity.data());
  }
  state.counters["Mpx_per_s"] = benchmark::Counter(static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

void runBM(benchmark::State& state, int threads, bool robust) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int nd = static_cast<int>(state.range(2));
  const SyntheticStereo& pair = texturedPair(w, h, nd);
  const cv::Mat left = stereonav::io::toMat(pair.left), right = stereonav::io::toMat(pair.right);
  auto bm = cv::StereoBM::create(nd, 9);
  bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
  bm->setPreFilterCap(31);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->setDisp12MaxDiff(robust ? 1 : -1);
  bm->setSpeckleWindowSize(robust ? 100 : 0);
  bm->setSpeckleRange(robust ? 2 * 16 : 0);  // StereoBM's speckle range is in its 1/16 px units
  const int previous = cv::getNumThreads();
  cv::setNumThreads(threads);
  cv::Mat disp;
  for (auto _ : state) {
    bm->compute(left, right, disp);
    benchmark::DoNotOptimize(disp.data);
  }
  cv::setNumThreads(previous);
  state.counters["Mpx_per_s"] = benchmark::Counter(static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

void runSgm(benchmark::State& state, int paths, int threads,
            stereonav::stereo::MatcherKernel kernel = stereonav::stereo::MatcherKernel::kAuto) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int nd = static_cast<int>(state.range(2));
  const SyntheticStereo& pair = texturedPair(w, h, nd);
  stereonav::stereo::SgmMatcherOptions o;
  o.num_disparities = nd;
  o.paths = paths;
  o.threads = threads;
  o.kernel = kernel;
  state.counters["peak_MB"] = stereonav::bench::peakMegabytes([&] {
    stereonav::stereo::SgmMatcher(o).compute(pair.left, pair.right);
  });
  stereonav::stereo::SgmMatcher matcher(o);
  stereonav::DisparityImage disparity;
  matcher.compute(pair.left, pair.right, disparity);  // buffers allocated: a robot's steady state
  for (auto _ : state) {
    matcher.compute(pair.left, pair.right, disparity);
    benchmark::DoNotOptimize(disparity.data());
  }
  state.counters["Mpx_per_s"] = benchmark::Counter(static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

void runSGBM(benchmark::State& state, int mode) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int nd = static_cast<int>(state.range(2));
  const SyntheticStereo& pair = texturedPair(w, h, nd);
  const cv::Mat left = stereonav::io::toMat(pair.left), right = stereonav::io::toMat(pair.right);
  auto sgbm = cv::StereoSGBM::create(0, nd, 5, 8 * 25, 32 * 25);
  sgbm->setMode(mode);
  const int previous = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::Mat disp;
  state.counters["peak_MB"] = stereonav::bench::peakMegabytes([&] {
    cv::Mat d;
    sgbm->compute(left, right, d);
  });
  for (auto _ : state) {
    sgbm->compute(left, right, disp);
    benchmark::DoNotOptimize(disp.data);
  }
  cv::setNumThreads(previous);
  state.counters["Mpx_per_s"] = benchmark::Counter(static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_StereoSad(benchmark::State& state) { runSad(state, 1, false); }
void BM_StereoSgm(benchmark::State& state) { runSgm(state, 4, 1); }
void BM_StereoSgm8Paths(benchmark::State& state) { runSgm(state, 8, 1); }
void BM_StereoSgmPortable(benchmark::State& state) { runSgm(state, 4, 1, stereonav::stereo::MatcherKernel::kPortable); }
void BM_StereoSgmThreads(benchmark::State& state) { runSgm(state, 4, static_cast<int>(state.range(3))); }
void BM_OpenCvStereoSGBM(benchmark::State& state) { runSGBM(state, cv::StereoSGBM::MODE_SGBM_3WAY); }
void BM_OpenCvStereoSGBMFivePaths(benchmark::State& state) { runSGBM(state, cv::StereoSGBM::MODE_SGBM); }
void BM_OpenCvStereoBM(benchmark::State& state) { runBM(state, 1, false); }
void BM_StereoSadRobust(benchmark::State& state) { runSad(state, 1, true); }
void BM_StereoSadPortable(benchmark::State& state) {
  runSad(state, 1, false, stereonav::stereo::MatcherKernel::kPortable);
}
void BM_OpenCvStereoBMRobust(benchmark::State& state) { runBM(state, 1, true); }
void BM_StereoSadThreads(benchmark::State& state) { runSad(state, static_cast<int>(state.range(3)), false); }
void BM_OpenCvStereoBMThreads(benchmark::State& state) { runBM(state, static_cast<int>(state.range(3)), false); }

}  // namespace

BENCHMARK(BM_StereoSad)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvStereoBM)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSadPortable)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSadRobust)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvStereoBMRobust)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSadThreads)->Args({640, 480, 64, 2})->Args({1280, 720, 128, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_OpenCvStereoBMThreads)->Args({640, 480, 64, 2})->Args({1280, 720, 128, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StereoSgm)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSgm8Paths)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSgmPortable)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvStereoSGBM)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvStereoSGBMFivePaths)->Args({640, 480, 64})->Args({1280, 720, 128})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StereoSgmThreads)->Args({640, 480, 64, 2})->Args({1280, 720, 128, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
