#pragma once
// Procedural surface textures for rendered stereo: smooth multi-octave value noise, deterministic
// in the seed, continuous in its coordinates (so a view from any camera samples the same surface).
#include <cstdint>

namespace stereonav::sim {

class NoiseTexture {
 public:
  /// feature_size: the coarsest octave's lattice spacing, in the units of the coordinates.
  NoiseTexture(std::uint64_t seed, double feature_size, int octaves = 3) noexcept
      : seed_(seed), feature_size_(feature_size), octaves_(octaves) {}
  /// Brightness in [0, 1].
  double at(double s, double t) const;

 private:
  std::uint64_t seed_;
  double feature_size_;
  int octaves_;
};

}  // namespace stereonav::sim
