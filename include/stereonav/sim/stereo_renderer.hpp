#pragma once
// The simulated stereo camera: left and right images of a World ray-cast from a rectified rig, with
// procedural textures, Lambert shading, a gain difference between the cameras and sensor noise;
// plus the left view's ground-truth disparity and depth.
#include "stereonav/core/image.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/sim/texture.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {

/// Defaults: the paper's Bumblebee (640x480, 12 cm baseline, about 66 degrees horizontal field of view).
struct StereoCameraModel {
  int width_px = 640;
  int height_px = 480;
  double hfov_rad = 1.1519173063162575;  ///< 66 degrees
  double baseline_m = 0.12;
  double right_gain = 0.95;   ///< the right camera's brightness relative to the left
  double noise_sigma = 1.5;   ///< Gaussian sensor noise [grey levels]
  void validate() const;
  RectifiedGeometry geometry() const;
};

/// What a render produces besides the grey pair and the left view's ground truth.
struct RenderOptions {
  bool colour = false;  ///< the left view in colour too (for pictures; the navigation stack sees grey)
};

struct RenderedStereo {
  ImageU8 left, right;
  ImageRgb8 left_colour;  ///< empty unless RenderOptions::colour
  DisparityImage disparity;  ///< ground truth of the left view [px]; NaN where nothing is hit
  DepthImage depth;          ///< ground truth z of the left view [m]
  RectifiedGeometry geometry;
};

class StereoRenderer {
 public:
  StereoRenderer(const World& world, const StereoCameraModel& camera, RenderOptions options = {});
  /// `left_camera_to_world`: the left camera's frame (x right, y down, z forward) in the world.
  /// Deterministic: the same pose and noise seed give the same images.
  RenderedStereo render(const geometry::Transform& left_camera_to_world, std::uint64_t noise_seed) const;
  /// The same into `out`, reusing its images (a simulation renders every cycle).
  void render(const geometry::Transform& left_camera_to_world, std::uint64_t noise_seed, RenderedStereo& out) const;

 private:
  static const std::vector<float>& noiseTable();  ///< 2^20 standard normal samples, shared

  const World& world_;
  StereoCameraModel camera_;
  RenderOptions options_;
  std::vector<NoiseTexture> textures_;  ///< one per Material
};

}  // namespace stereonav::sim
