#pragma once
// What `map`, `map-eval` and the benchmarks share: the perception pipeline's flags, and a simulator
// frame rendered from a robot standing on the terrain.
#include <CLI/CLI.hpp>

#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/mapping/local_grid.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/stereo_renderer.hpp"

namespace stereonav::app {

/// The matcher's flags (robust preset, 128 disparities by default), then --cell --range --slope-limit --step-limit --overhang-limit --no-noise-widening --rule
/// --unknown-passable --arc-length --speed --stride, bound to `options`.
void addPipelineFlags(CLI::App& cmd, perception::FramePipelineOptions& options);

/// A view from the simulated robot: where it stands and where its head points.
struct SimView {
  Pose3 robot;
  double pan_rad = 0, tilt_rad = 0;
  mapping::FrameTransform level() const;  ///< camera -> level frame for this view (nominal mount)
};

/// The robot standing at `where` (height, pitch, roll from the terrain).
SimView viewFrom(const sim::World& world, const Pose2& where, double pan_rad, double tilt_rad);

/// Renders a view (nominal mount).
void renderView(const sim::StereoRenderer& renderer, const SimView& view, std::uint64_t noise_seed,
                sim::RenderedStereo& out);

/// Throws Error when the robot (a start pose, a goal) at `where` would stand in an obstacle or
/// outside the world; `flag` names the option in the message.
void requireFreeSpot(const sim::World& world, const Eigen::Vector2d& where, const char* flag);

/// --estimator's value; throws Error naming the choices.
positioning::EstimatorKind parseEstimatorKind(const std::string& name);

}  // namespace stereonav::app
