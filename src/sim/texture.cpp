#include "stereonav/sim/texture.hpp"

#include <cmath>

#include "stereonav/core/rng.hpp"

namespace stereonav::sim {
namespace {

double smooth(double t) { return t * t * (3.0 - 2.0 * t); }

double valueNoise(std::uint64_t seed, double s, double t) {
  const double fs = std::floor(s), ft = std::floor(t);
  const auto i = static_cast<std::int64_t>(fs), j = static_cast<std::int64_t>(ft);
  const double a = smooth(s - fs), b = smooth(t - ft);
  const double v00 = hashUnit(seed, i, j), v10 = hashUnit(seed, i + 1, j);
  const double v01 = hashUnit(seed, i, j + 1), v11 = hashUnit(seed, i + 1, j + 1);
  return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
}

}  // namespace

double NoiseTexture::at(double s, double t) const {
  double sum = 0.0, weight = 0.0, amplitude = 1.0, scale = 1.0 / feature_size_;
  for (int o = 0; o < octaves_; ++o) {
    sum += amplitude * valueNoise(seed_ + static_cast<std::uint64_t>(o) * 0x51ED27ull, s * scale, t * scale);
    weight += amplitude;
    amplitude *= 0.6;
    scale *= 2.0;
  }
  return sum / weight;
}

}  // namespace stereonav::sim
