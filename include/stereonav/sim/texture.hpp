#pragma once
// Procedural surface textures for rendered stereo: smooth multi-octave value noise, deterministic
// in the seed, continuous in its coordinates (so a view from any camera samples the same surface).
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace stereonav::sim {

class NoiseTexture {
 public:
  static constexpr int kMaxOctaves = 4;
  /// feature_size: the coarsest octave's lattice spacing, in the units of the coordinates.
  NoiseTexture(std::uint64_t seed, double feature_size, int octaves = 3);
  /// Brightness in [0, 1]. `finest`: the smallest feature worth drawing (e.g. 1.5 pixel footprints);
  /// finer octaves fade out, as a lens and the pixel area would blur them (no aliasing).
  double at(double s, double t, double finest = 0.0) const;

 private:
  // One octave per lane, computed once (the renderer samples a texture twice per pixel); at() evaluates
  // the octaves together, branch-free (as one AVX2 vector where the CPU has it). Unused lanes have
  // amplitude 0.
  std::array<double, kMaxOctaves> scale_{};      ///< lattice cells per coordinate unit
  std::array<double, kMaxOctaves> feature_{};    ///< 1 / scale: the octave's feature size
  std::array<double, kMaxOctaves> amplitude_{};  ///< 0.6^o / the sum of the amplitudes
  std::array<double, kMaxOctaves> offset_s_{}, offset_t_{};  ///< each octave reads the lattice at its own offset
  /// Per lattice cell (i, j), the four corners of its square as bytes (v(i,j), v(i+1,j), v(i,j+1),
  /// v(i+1,j+1), in 1/255): one load gives a cell. Shared by copies.
  std::shared_ptr<const std::vector<std::uint32_t>> table_;
  const std::uint32_t* cells_ = nullptr;  ///< table_'s data
};

}  // namespace stereonav::sim
