#include "stereonav/sim/synthetic_stereo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "stereonav/core/rng.hpp"
#include "stereonav/sim/texture.hpp"

namespace stereonav::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint8_t toGrey(double value01, double noise) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(value01 * 255.0 + noise), 0L, 255L));
}

/// The strip seen at right-image column ur (continuous): the one with the largest disparity.
std::optional<std::pair<std::size_t, double>> visibleAtRight(const std::vector<DisparityStrip>& strips, double ur,
                                                             double v) {
  std::optional<std::pair<std::size_t, double>> best;
  double best_d = -1e300;
  for (std::size_t k = 0; k < strips.size(); ++k) {
    const DisparityStrip& s = strips[k];
    const double u = (ur + s.d0_px + s.dv * v) / (1.0 - s.du);  // solve u - d(u, v) = ur
    if (u < s.u_begin || u >= s.u_end) continue;
    const double d = s.at(u, v);
    if (d > best_d) {
      best_d = d;
      best = std::make_pair(k, u);
    }
  }
  return best;
}

}  // namespace

SyntheticStereo makeShiftedTexturePair(int width, int height, const std::vector<DisparityStrip>& strips,
                                       std::uint64_t seed, double feature_px, double noise_sigma) {
  // Band-limited like an image through a lens: no octave finer than 1.5 px (finer detail would alias,
  // and no sampling of it could be matched to a fraction of a pixel).
  // At most NoiseTexture::kMaxOctaves: from 24 px features on, the finest octaves are left out.
  const int octaves = std::clamp(static_cast<int>(std::floor(std::log2(feature_px / 1.5))) + 1, 1, NoiseTexture::kMaxOctaves);
  const NoiseTexture texture(seed, feature_px, octaves);
  const NoiseTexture unseen(seed ^ 0xABCDEFull, feature_px, octaves);  // what only the right camera sees
  Rng rng(seed * 7 + 1);
  SyntheticStereo out;
  out.left = ImageU8(width, height);
  out.right = ImageU8(width, height);
  out.disparity = DisparityImage(width, height, kNaN);
  out.occluded = ImageU8(width, height, 0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      out.left(u, v) = toGrey(texture.at(u, v), noise_sigma > 0 ? rng.normal(0, noise_sigma) : 0.0);
      for (std::size_t k = 0; k < strips.size(); ++k) {
        if (u < strips[k].u_begin || u >= strips[k].u_end) continue;
        const double d = strips[k].at(u, v);
        out.disparity(u, v) = static_cast<float>(d);
        const auto seen = visibleAtRight(strips, u - d, v);
        const bool visible = u - d >= 0 && seen && seen->first == k;
        out.occluded(u, v) = visible ? 0 : 255;
      }
    }
    for (int ur = 0; ur < width; ++ur) {
      const auto seen = visibleAtRight(strips, ur, v);
      const double value = seen ? texture.at(seen->second, v) : unseen.at(ur, v);
      out.right(ur, v) = toGrey(value, noise_sigma > 0 ? rng.normal(0, noise_sigma) : 0.0);
    }
  }
  return out;
}

}  // namespace stereonav::sim
