#pragma once
// Procedural surface textures for rendered stereo: smooth multi-octave value noise, deterministic
// in the seed, continuous in its coordinates (so a view from any camera samples the same surface).
#include <cstdint>
#include <memory>
#include <vector>

namespace stereonav::sim {

class NoiseTexture {
 public:
  /// feature_size: the coarsest octave's lattice spacing, in the units of the coordinates.
  NoiseTexture(std::uint64_t seed, double feature_size, int octaves = 3);
  /// Brightness in [0, 1]. `finest`: the smallest feature worth drawing (e.g. 1.5 pixel footprints);
  /// finer octaves fade out, as a lens and the pixel area would blur them (no aliasing).
  double at(double s, double t, double finest = 0.0) const;

 private:
  double lattice(std::int64_t i, std::int64_t j) const;
  double valueNoise(double s, double t) const;

  double feature_size_;
  int octaves_;
  std::shared_ptr<const std::vector<float>> table_;  ///< kTableSize^2 lattice values, shared by copies
};

}  // namespace stereonav::sim
