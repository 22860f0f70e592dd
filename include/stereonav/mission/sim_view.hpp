#pragma once
// The simulated robot standing somewhere in a world and looking: a rendered frame from a pose, a free
// spot check, goal picking by pixel of the start view. What `map`, `map-eval`, `run --goal-pixel`
// and the benchmarks share.
#include <cstdint>

#include <Eigen/Core>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/mapping/local_grid.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::mission {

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

/// Goal picking by pixel: the world point under left pixel (u, v) of the start view (head at the
/// mission's tilt), through the robot's matcher. Throws Error outside the image or on an invalid
/// disparity.
Eigen::Vector2d goalFromPixel(const sim::World& world, const behavior::MissionOptions& options, int u, int v,
                              std::uint64_t seed);

}  // namespace stereonav::mission
