// Ray casting of a World's convex solids, cylinders and floor, with tile culling: each solid is
// projected into the image (its bounding box's corners), and a pixel tests only the solids whose
// projection covers its 16x16 tile.
#include "stereonav/sim/stereo_renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "stereonav/core/validate.hpp"
#include "stereonav/sim/texture.hpp"

namespace stereonav::sim {

void StereoCameraModel::validate() const {
  requireInRange("camera.width_px", width_px, 16, 4096);
  requireInRange("camera.height_px", height_px, 16, 4096);
  requireThat(hfov_rad > 0.1 && hfov_rad < 3.0, "camera.hfov", hfov_rad, "in (0.1, 3) rad");
  requireThat(baseline_m > 0.0 && baseline_m < 2.0, "camera.baseline_m", baseline_m, "in (0, 2) m");
  requireThat(right_gain > 0.5 && right_gain < 1.5, "camera.right_gain", right_gain, "in (0.5, 1.5)");
  requireThat(noise_sigma >= 0.0 && noise_sigma < 50.0, "camera.noise_sigma", noise_sigma, "in [0, 50)");
}

RectifiedGeometry StereoCameraModel::geometry() const {
  RectifiedGeometry g;
  g.width_px = width_px;
  g.height_px = height_px;
  g.focal_px = 0.5 * width_px / std::tan(0.5 * hfov_rad);
  g.cx_px = 0.5 * (width_px - 1);
  g.cy_px = 0.5 * (height_px - 1);
  g.baseline_m = baseline_m;
  return g;
}

namespace {

constexpr int kTile = 16;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Hit {
  double t = kInf;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Material material = Material::kConcrete;
};

/// Ray o + t d against a convex solid (Cyrus-Beck clipping against its planes).
void intersectSolid(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Solid& s, Hit& hit) {
  double t_in = 0.0, t_out = hit.t;
  int entering = -1;
  for (std::size_t i = 0; i < s.planes.size(); ++i) {
    const Eigen::Vector4d& p = s.planes[i];
    const double denom = p[0] * d.x() + p[1] * d.y() + p[2] * d.z();
    const double dist = p[3] - (p[0] * o.x() + p[1] * o.y() + p[2] * o.z());
    if (std::abs(denom) < 1e-12) {
      if (dist < 0) return;
      continue;
    }
    const double t = dist / denom;
    if (denom < 0) {
      if (t > t_in) {
        t_in = t;
        entering = static_cast<int>(i);
      }
    } else {
      t_out = std::min(t_out, t);
    }
    if (t_in > t_out) return;
  }
  if (entering < 0 || t_in >= hit.t) return;  // starting inside, or farther than what is already hit
  hit.t = t_in;
  const Eigen::Vector4d& p = s.planes[static_cast<std::size_t>(entering)];
  hit.normal = Eigen::Vector3d(p[0], p[1], p[2]);
  hit.material = s.material;
}

void intersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const CylinderSolid& c, Hit& hit) {
  const double ox = o.x() - c.centre.x(), oy = o.y() - c.centre.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  const auto accept = [&](double t, Eigen::Vector3d n) {
    if (t > 1e-9 && t < hit.t) {
      hit.t = t;
      hit.normal = n;
      hit.material = c.material;
    }
  };
  if (a > 1e-12) {
    const double b = ox * d.x() + oy * d.y(), cc = ox * ox + oy * oy - c.radius_m * c.radius_m;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (z >= c.z_bottom_m && z <= c.z_top_m) {
        accept(t, Eigen::Vector3d((ox + t * d.x()) / c.radius_m, (oy + t * d.y()) / c.radius_m, 0.0));
      }
    }
  }
  if (std::abs(d.z()) > 1e-12 && o.z() > c.z_top_m) {  // the top cap
    const double t = (c.z_top_m - o.z()) / d.z();
    const double x = ox + t * d.x(), y = oy + t * d.y();
    if (x * x + y * y <= c.radius_m * c.radius_m) accept(t, Eigen::Vector3d::UnitZ());
  }
}

/// Texture families: feature size [m], octaves, and a tint for the colour image.
struct MaterialLook {
  double feature_m;
  int octaves;
  double contrast;
  Rgb8 tint;
};
constexpr std::array<MaterialLook, 6> kLooks = {{
    {0.06, 4, 0.9, Rgb8{200, 195, 185}},  // concrete: grainy, all scales
    {0.05, 4, 1.0, Rgb8{190, 140, 90}},   // wood (plus grain lines)
    {0.40, 4, 0.5, Rgb8{230, 228, 220}},  // paint: weak texture, as real walls
    {0.02, 4, 0.9, Rgb8{90, 120, 170}},   // fabric
    {0.15, 4, 0.6, Rgb8{150, 155, 160}},  // metal
    {0.30, 2, 0.5, Rgb8{210, 200, 190}},  // tile (plus a grid of joints)
}};

}  // namespace

StereoRenderer::StereoRenderer(const World& world, const StereoCameraModel& camera) : world_(world), camera_(camera) {
  camera_.validate();
  for (std::size_t m = 0; m < kLooks.size(); ++m)
    textures_.emplace_back(world_.texture_seed * 131 + m, kLooks[m].feature_m, kLooks[m].octaves);
}

RenderedStereo StereoRenderer::render(const geometry::Transform& cam_to_world, std::uint64_t noise_seed) const {
  RenderedStereo out;
  render(cam_to_world, noise_seed, out);
  return out;
}

void StereoRenderer::render(const geometry::Transform& cam_to_world, std::uint64_t noise_seed, RenderedStereo& out) const {
  const int w = camera_.width_px, h = camera_.height_px;
  out.geometry = camera_.geometry();
  const RectifiedGeometry& g = out.geometry;
  const Eigen::Matrix3d R = cam_to_world.linear();
  const Eigen::Vector3d origin_left = cam_to_world.translation();
  const Eigen::Vector3d origin_right = origin_left + R * Eigen::Vector3d(camera_.baseline_m, 0, 0);

  const std::vector<NoiseTexture>& textures = textures_;

  // Tile culling: which solids / cylinders may appear in each tile (of either view).
  const int tiles_x = (w + kTile - 1) / kTile, tiles_y = (h + kTile - 1) / kTile;
  std::vector<std::vector<int>> tile_solids(static_cast<std::size_t>(tiles_x * tiles_y));
  std::vector<std::vector<int>> tile_cylinders(tile_solids.size());
  const Eigen::Isometry3d world_to_cam = cam_to_world.inverse();
  const auto cull = [&](const Eigen::AlignedBox3d& box, int index, std::vector<std::vector<int>>& lists) {
    double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
    bool behind = false;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = world_to_cam * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      if (p.z() < 0.02) {
        behind = true;
        break;
      }
      for (const double ox : {0.0, -camera_.baseline_m}) {  // the left view and the right one
        const double u = g.cx_px + g.focal_px * (p.x() + ox) / p.z(), v = g.cy_px + g.focal_px * p.y() / p.z();
        u0 = std::min(u0, u);
        u1 = std::max(u1, u);
        v0 = std::min(v0, v);
        v1 = std::max(v1, v);
      }
    }
    if (behind) {  // a corner behind the camera: keep it everywhere unless it is wholly behind
      bool any_front = false;
      for (int c = 0; c < 8; ++c)
        any_front |= (world_to_cam * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))).z() > 0.0;
      if (!any_front) return;
      u0 = v0 = -kInf;
      u1 = v1 = kInf;
    }
    const int tx0 = std::max(0, static_cast<int>(std::floor(u0 / kTile))), tx1 = std::min(tiles_x - 1, static_cast<int>(std::floor(u1 / kTile)));
    const int ty0 = std::max(0, static_cast<int>(std::floor(v0 / kTile))), ty1 = std::min(tiles_y - 1, static_cast<int>(std::floor(v1 / kTile)));
    for (int ty = ty0; ty <= ty1; ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) lists[static_cast<std::size_t>(ty * tiles_x + tx)].push_back(index);
  };
  // The room itself (floor, outer walls, ceiling: the solids of no object) is one box, traced analytically.
  for (std::size_t i = 0; i < world_.solids.size(); ++i)
    if (world_.solids[i].object >= 0) cull(world_.solids[i].bounds, static_cast<int>(i), tile_solids);
  for (std::size_t i = 0; i < world_.cylinders.size(); ++i) {
    const CylinderSolid& c = world_.cylinders[i];
    Eigen::AlignedBox3d box(Eigen::Vector3d(c.centre.x() - c.radius_m, c.centre.y() - c.radius_m, c.z_bottom_m),
                            Eigen::Vector3d(c.centre.x() + c.radius_m, c.centre.y() + c.radius_m, c.z_top_m));
    cull(box, static_cast<int>(i), tile_cylinders);
  }

  const Eigen::Vector3d room_lo(world_.x_min_m, world_.y_min_m, 0.0), room_hi(world_.x_max_m, world_.y_max_m, world_.wall_height_m);
  const auto trace = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d, std::size_t tile) {
    Hit hit;
    // Inside the room box, the ray leaves it through the nearest face ahead: floor, a wall or the ceiling.
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) continue;
      const double t = ((d[a] > 0 ? room_hi[a] : room_lo[a]) - o[a]) / d[a];
      if (t > 0 && t < hit.t) {
        hit.t = t;
        hit.normal = Eigen::Vector3d::Zero();
        hit.normal[a] = d[a] > 0 ? -1.0 : 1.0;
        hit.material = a == 2 && d[a] < 0 ? Material::kConcrete : Material::kPaint;
      }
    }
    for (int i : tile_solids[tile]) intersectSolid(o, d, world_.solids[static_cast<std::size_t>(i)], hit);
    for (int i : tile_cylinders[tile]) intersectCylinder(o, d, world_.cylinders[static_cast<std::size_t>(i)], hit);
    return hit;
  };
  // Brightness of a surface point seen at distance z (for band-limiting its texture).
  const auto shade = [&](const Hit& hit, const Eigen::Vector3d& p, double z) {
    const auto m = static_cast<std::size_t>(hit.material);
    double s, q;
    if (std::abs(hit.normal.z()) > 0.7) {
      s = p.x();
      q = p.y();
    } else {
      const Eigen::Vector3d tangent = Eigen::Vector3d(-hit.normal.y(), hit.normal.x(), 0.0).normalized();
      s = p.dot(tangent);
      q = p.z();
    }
    const double footprint = 1.5 * z / g.focal_px;
    double value = textures[m].at(s, q, footprint);
    if (hit.material == Material::kWood) value = 0.65 * value + 0.35 * (0.5 + 0.5 * std::sin(30.0 * s + 6.0 * value));
    if (hit.material == Material::kTile) {
      const double js = std::abs(s - std::round(s / 0.3) * 0.3), jq = std::abs(q - std::round(q / 0.3) * 0.3);
      if (std::min(js, jq) < 0.006 && footprint < 0.02) value *= 0.6;
    }
    const double contrast = kLooks[m].contrast * world_.texture_contrast;
    const double albedo = std::clamp(0.55 + contrast * (value - 0.5), 0.05, 1.0);
    const double lambert = std::max(0.0, hit.normal.dot(world_.light_direction));
    return albedo * (world_.ambient + (1.0 - world_.ambient) * lambert);
  };
  const auto toGrey = [](double value01, double noise) {
    return static_cast<std::uint8_t>(std::clamp(value01 * 255.0 + noise + 0.5, 0.0, 255.0));
  };

  // Sensor noise: a fixed table of Gaussian samples walked from a seeded offset with a seeded odd
  // stride (deterministic per seed, exactly Gaussian, and much cheaper than a Box-Muller per pixel).
  Rng rng(noise_seed);
  const std::vector<float>& gauss = noiseTable();
  const std::size_t mask = gauss.size() - 1;
  std::size_t at = rng.nextU64() & mask;
  const std::size_t stride = (rng.nextU64() & mask) | 1u;
  const auto noise = [&] {
    at = (at + stride) & mask;
    return camera_.noise_sigma * gauss[at];
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto fresh = [&](auto& image, auto fill) {
    if (image.width() != w || image.height() != h) image = std::decay_t<decltype(image)>(w, h, fill);
    else std::fill(image.pixels().begin(), image.pixels().end(), fill);
  };
  fresh(out.left, std::uint8_t{0});
  fresh(out.right, std::uint8_t{0});
  fresh(out.left_colour, Rgb8{});
  fresh(out.disparity, nan);
  fresh(out.depth, nan);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t tile = static_cast<std::size_t>((v / kTile) * tiles_x + u / kTile);
      const Eigen::Vector3d dir = R * Eigen::Vector3d((u - g.cx_px) / g.focal_px, (v - g.cy_px) / g.focal_px, 1.0);
      const Hit l = trace(origin_left, dir, tile);
      double value = 0.0;
      if (std::isfinite(l.t)) {
        value = shade(l, origin_left + l.t * dir, l.t);  // t is the camera z: dir has unit z in the camera frame
        out.depth(u, v) = static_cast<float>(l.t);
        out.disparity(u, v) = static_cast<float>(g.disparityFromDepth(l.t));
      }
      out.left(u, v) = toGrey(value, noise());
      const Rgb8 tint = kLooks[static_cast<std::size_t>(l.material)].tint;
      out.left_colour(u, v) = Rgb8{toGrey(value * tint.r / 255.0, 0), toGrey(value * tint.g / 255.0, 0),
                                   toGrey(value * tint.b / 255.0, 0)};
      const Hit r = trace(origin_right, dir, tile);
      const double value_r = std::isfinite(r.t) ? shade(r, origin_right + r.t * dir, r.t) : 0.0;
      out.right(u, v) = toGrey(camera_.right_gain * value_r, noise());
    }
  }
}

const std::vector<float>& StereoRenderer::noiseTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(1u << 20);  // more than a frame needs: no sample repeats within a pair
    Rng rng(0x5EED);
    for (float& x : t) x = static_cast<float>(rng.normal());
    return t;
  }();
  return table;
}

}  // namespace stereonav::sim
