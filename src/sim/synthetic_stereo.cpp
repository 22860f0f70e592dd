#include "stereonav/sim/synthetic_stereo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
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

namespace {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  double s = 0, q = 0;  ///< surface texture coordinates [m]
  double shade = 1.0;
  int material = 0;
};

struct Box {
  std::array<double, 3> lo, hi;  ///< camera-aligned world frame: x right, y down, z forward [m]
  int material;
};

/// Ray o + t dir against an axis-aligned box (slab method); fills the hit when nearer.
void intersectBox(const std::array<double, 3>& o, const std::array<double, 3>& dir, const Box& b, Hit& hit) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return;
      continue;
    }
    double ta = (b.lo[a] - o[a]) / dir[a], tb = (b.hi[a] - o[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) {
      t0 = ta;
      axis = a;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return;
  }
  if (axis < 0 || t0 >= hit.t) return;
  const double p[3] = {o[0] + t0 * dir[0], o[1] + t0 * dir[1], o[2] + t0 * dir[2]};
  hit.t = t0;
  hit.material = b.material;
  // Face coordinates: the two axes other than the face normal; shading by face orientation.
  static constexpr double kShade[3] = {0.75, 1.0, 0.9};
  const int s_axis = axis == 0 ? 2 : 0, q_axis = axis == 1 ? 2 : 1;
  hit.s = p[s_axis];
  hit.q = p[q_axis];
  hit.shade = kShade[axis];
}

}  // namespace

SyntheticStereo renderDemoScene(int width, int height, std::uint64_t seed) {
  SyntheticStereo out;
  RectifiedGeometry& g = out.geometry;
  g.width_px = width;
  g.height_px = height;
  const double hfov_rad = 66.0 * std::numbers::pi / 180.0;
  g.focal_px = 0.5 * width / std::tan(0.5 * hfov_rad);
  g.cx_px = 0.5 * (width - 1);
  g.cy_px = 0.5 * (height - 1);
  g.baseline_m = 0.12;
  const double camera_height_m = 0.6;
  // Room in the camera-aligned frame: floor at y = +camera height, walls, two boxes and a cabinet.
  const double floor_y = camera_height_m;
  const std::vector<Box> boxes = {
      {{-2.2, -2.0, -1.0}, {-2.0, floor_y, 9.0}, 1},   // left wall (concrete)
      {{2.4, -2.0, -1.0}, {2.6, floor_y, 9.0}, 1},     // right wall
      {{-2.2, -2.0, 7.0}, {2.6, floor_y, 7.2}, 2},     // back wall (weakly textured paint)
      {{-2.2, -2.2, -1.0}, {2.6, -2.0, 9.0}, 2},       // ceiling (paint)
      {{-0.9, floor_y - 0.45, 1.9}, {-0.3, floor_y, 2.4}, 3},  // a wooden box
      {{0.4, floor_y - 0.9, 3.2}, {1.1, floor_y, 3.8}, 3},     // a taller box
      {{-1.9, floor_y - 1.2, 4.5}, {-1.3, floor_y, 5.1}, 4},   // a fabric-covered cabinet
  };
  const std::array<NoiseTexture, 5> textures = {
      NoiseTexture(seed + 11, 0.03, 4),  // floor: fine concrete-like grain
      NoiseTexture(seed + 12, 0.05, 4),  // walls
      NoiseTexture(seed + 13, 0.20, 2),  // back wall: weak texture
      NoiseTexture(seed + 14, 0.02, 4),  // wood
      NoiseTexture(seed + 15, 0.015, 3), // fabric
  };
  const auto shadeHit = [&](const Hit& hit) {
    const NoiseTexture& tex = textures[static_cast<std::size_t>(hit.material)];
    double value = tex.at(hit.s, hit.q);
    if (hit.material == 3) {  // wood: grain lines whose spacing wanders with the noise
      value = 0.6 * value + 0.4 * (0.5 + 0.5 * std::sin(hit.s * 40.0 + 3.0 * tex.at(hit.q * 0.1, hit.s * 0.1)));
    }
    if (hit.material == 2) value = 0.75 + 0.15 * value;
    return std::clamp(hit.shade * (0.15 + 0.8 * value), 0.0, 1.0);
  };
  const auto trace = [&](double cam_x, double u, double v) {
    const std::array<double, 3> o = {cam_x, 0.0, 0.0};
    const std::array<double, 3> dir = {(u - g.cx_px) / g.focal_px, (v - g.cy_px) / g.focal_px, 1.0};
    Hit hit;
    if (dir[1] > 1e-9) {  // floor
      const double t = floor_y / dir[1];
      hit.t = t;
      hit.s = o[0] + t * dir[0];
      hit.q = t;
      hit.shade = 0.95;
      hit.material = 0;
    }
    for (const Box& b : boxes) intersectBox(o, dir, b, hit);
    return hit;
  };

  Rng rng(seed);
  out.left = ImageU8(width, height);
  out.right = ImageU8(width, height);
  out.left_colour = ImageRgb8(width, height);
  out.disparity = DisparityImage(width, height, kNaN);
  out.depth = DepthImage(width, height, kNaN);
  out.occluded = ImageU8(width, height, 0);
  const double right_gain = 0.94, noise_sigma = 1.5;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Hit l = trace(0.0, u, v);
      const double value = std::isfinite(l.t) ? shadeHit(l) : 0.0;
      out.left(u, v) = toGrey(value, rng.normal(0, noise_sigma));
      static constexpr std::array<Rgb8, 5> kTint = {Rgb8{200, 190, 170}, Rgb8{210, 210, 215}, Rgb8{230, 225, 210},
                                                     Rgb8{190, 140, 90}, Rgb8{90, 120, 170}};
      const Rgb8 tint = kTint[static_cast<std::size_t>(l.material)];
      out.left_colour(u, v) = Rgb8{toGrey(value * tint.r / 255.0, 0), toGrey(value * tint.g / 255.0, 0),
                                   toGrey(value * tint.b / 255.0, 0)};
      const Hit r = trace(g.baseline_m, u, v);
      out.right(u, v) = toGrey(right_gain * (std::isfinite(r.t) ? shadeHit(r) : 0.0), rng.normal(0, noise_sigma));
      if (std::isfinite(l.t)) {
        const double z = l.t;  // dir has z = 1, so t is the depth
        out.depth(u, v) = static_cast<float>(z);
        const double d = g.disparityFromDepth(z);
        out.disparity(u, v) = static_cast<float>(d);
        // Occluded when the right camera's ray towards this point hits something nearer.
        const double px = (u - g.cx_px) / g.focal_px * z, py = (v - g.cy_px) / g.focal_px * z;
        const double ur = g.cx_px + g.focal_px * (px - g.baseline_m) / z;
        const Hit seen = trace(g.baseline_m, ur, g.cy_px + g.focal_px * py / z);
        out.occluded(u, v) = (ur < 0 || seen.t < z - 1e-3 * z - 1e-4) ? 255 : 0;
      }
    }
  }
  return out;
}

}  // namespace stereonav::sim
