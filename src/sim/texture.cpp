#include "stereonav/sim/texture.hpp"

#include <algorithm>
#include <cmath>

#include "stereonav/core/rng.hpp"

namespace stereonav::sim {
namespace {

constexpr int kTableBits = 8, kTableSize = 1 << kTableBits;  // the lattice repeats every 256 features

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

}  // namespace

NoiseTexture::NoiseTexture(std::uint64_t seed, double feature_size, int octaves)
    : feature_size_(feature_size), octaves_(octaves) {
  auto table = std::make_shared<std::vector<float>>(static_cast<std::size_t>(kTableSize * kTableSize));
  for (int j = 0; j < kTableSize; ++j)
    for (int i = 0; i < kTableSize; ++i)
      (*table)[static_cast<std::size_t>(j * kTableSize + i)] = static_cast<float>(hashUnit(seed, i, j));
  table_ = std::move(table);
}

double NoiseTexture::lattice(std::int64_t i, std::int64_t j) const {
  return (*table_)[static_cast<std::size_t>(((j & (kTableSize - 1)) << kTableBits) | (i & (kTableSize - 1)))];
}

double NoiseTexture::valueNoise(double s, double t) const {
  const double fs = std::floor(s), ft = std::floor(t);
  const auto i = static_cast<std::int64_t>(fs), j = static_cast<std::int64_t>(ft);
  const double a = smooth(s - fs), b = smooth(t - ft);
  const double v00 = lattice(i, j), v10 = lattice(i + 1, j), v01 = lattice(i, j + 1), v11 = lattice(i + 1, j + 1);
  return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
}

double NoiseTexture::at(double s, double t, double finest) const {
  double sum = 0.0, weight = 0.0, amplitude = 1.0, scale = 1.0 / feature_size_;
  for (int o = 0; o < octaves_; ++o) {
    const double feature = 1.0 / scale;
    // Full weight down to 2x the finest feature, fading to nothing at the finest (an octave finer than a
    // pixel would alias); the mean (0.5) replaces what fades.
    const double keep = finest > 0.0 ? std::clamp((feature - finest) / finest, 0.0, 1.0) : 1.0;
    if (keep <= 0.0) {
      sum += amplitude * 0.5;
    } else {
      // Each octave reads the lattice at its own offset, so the octaves do not line up.
      const double n = valueNoise(s * scale + 37.0 * o, t * scale + 91.0 * o);
      sum += amplitude * (keep * n + (1.0 - keep) * 0.5);
    }
    weight += amplitude;
    amplitude *= 0.6;
    scale *= 2.0;
  }
  return sum / weight;
}

}  // namespace stereonav::sim
