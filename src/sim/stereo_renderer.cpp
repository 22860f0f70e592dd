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

/// What shading needs of a face, worked out once: the texture's horizontal axis on a vertical face,
/// and the Lambert light on it.
struct FaceLook {
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitX();
  bool horizontal = true;  ///< textured in (x, y) instead of (along the face, z)
  double light = 1.0;      ///< ambient + (1 - ambient) max(0, n . light direction)
};

FaceLook faceLook(const Eigen::Vector3d& normal, const World& world) {
  FaceLook look;
  look.horizontal = std::abs(normal.z()) > 0.7;
  if (!look.horizontal) look.tangent = Eigen::Vector3d(-normal.y(), normal.x(), 0.0).normalized();
  look.light = world.ambient + (1.0 - world.ambient) * std::max(0.0, normal.dot(world.light_direction));
  return look;
}

struct Hit {
  double t = kInf;
  const FaceLook* look = nullptr;  ///< null for a cylinder's side: `normal` then says which way it faces
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Material material = Material::kConcrete;
  Eigen::Vector2d moved_m = Eigen::Vector2d::Zero();  ///< the surface's own motion: its texture goes with it
};

/// The left and the right ray (the same direction d from two origins) against a convex solid:
/// Cyrus-Beck clipping against its planes, sharing each plane's 1 / (n . d) between the two rays.
/// dist_*[i]: plane i's offset from each origin, d_i - n_i . o, worked out once a frame.
void intersectSolidStereo(const Eigen::Vector3d& d, const Solid& s, const double* dist_l, const double* dist_r,
                          const FaceLook* looks, Hit& hit_l, Hit& hit_r) {
  double in_l = 0.0, out_l = hit_l.t, in_r = 0.0, out_r = hit_r.t;
  int enter_l = -1, enter_r = -1;
  bool alive_l = true, alive_r = true;
  for (std::size_t i = 0; i < s.planes.size() && (alive_l || alive_r); ++i) {
    const Eigen::Vector4d& p = s.planes[i];
    const double denom = p[0] * d.x() + p[1] * d.y() + p[2] * d.z();
    if (std::abs(denom) < 1e-12) {  // parallel: outside this plane means a miss
      alive_l &= dist_l[i] >= 0;
      alive_r &= dist_r[i] >= 0;
      continue;
    }
    const double inv = 1.0 / denom, t_l = dist_l[i] * inv, t_r = dist_r[i] * inv;
    if (denom < 0) {
      if (t_l > in_l) in_l = t_l, enter_l = static_cast<int>(i);
      if (t_r > in_r) in_r = t_r, enter_r = static_cast<int>(i);
    } else {
      out_l = std::min(out_l, t_l);
      out_r = std::min(out_r, t_r);
    }
    alive_l &= in_l <= out_l;
    alive_r &= in_r <= out_r;
  }
  // A hit needs an entering plane (not starting inside) nearer than what is already hit.
  const auto accept = [&](bool alive, int enter, double t, Hit& hit) {
    if (!alive || enter < 0 || t >= hit.t) return;
    const auto k = static_cast<std::size_t>(enter);
    hit.t = t;
    hit.look = &looks[k];
    hit.normal = s.planes[k].head<3>();
    hit.material = s.material;
    hit.moved_m.setZero();
  };
  accept(alive_l, enter_l, in_l, hit_l);
  accept(alive_r, enter_r, in_r, hit_r);
}

void intersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const CylinderSolid& c, Hit& hit) {
  const double ox = o.x() - c.centre.x(), oy = o.y() - c.centre.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  const auto accept = [&](double t, Eigen::Vector3d n) {
    if (t > 1e-9 && t < hit.t) {
      hit.t = t;
      hit.look = nullptr;
      hit.normal = n;
      hit.material = c.material;
      hit.moved_m = c.moved_m;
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

StereoRenderer::StereoRenderer(const World& world, const StereoCameraModel& camera, RenderOptions options)
    : world_(world), camera_(camera), options_(options) {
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
    // Clamped as doubles: an infinite bound (a corner behind the camera) must not reach the cast.
    const auto tileOf = [](double px, int tiles) {  // -1 and `tiles` stand for off the image
      return static_cast<int>(std::clamp(std::floor(px / kTile), -1.0, static_cast<double>(tiles)));
    };
    const int tx0 = std::max(0, tileOf(u0, tiles_x)), tx1 = std::min(tiles_x - 1, tileOf(u1, tiles_x));
    const int ty0 = std::max(0, tileOf(v0, tiles_y)), ty1 = std::min(tiles_y - 1, tileOf(v1, tiles_y));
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

  // Per frame, what every pixel would otherwise recompute: each face's look, and each solid plane's
  // offset from the two camera centres (d_i - n_i . o).
  std::vector<std::size_t> plane_base(world_.solids.size() + 1, 0);
  for (std::size_t i = 0; i < world_.solids.size(); ++i) plane_base[i + 1] = plane_base[i] + world_.solids[i].planes.size();
  std::vector<FaceLook> looks(plane_base.back());
  std::vector<double> dist_l(plane_base.back()), dist_r(plane_base.back());
  for (std::size_t i = 0; i < world_.solids.size(); ++i) {
    for (std::size_t k = 0; k < world_.solids[i].planes.size(); ++k) {
      const Eigen::Vector4d& p = world_.solids[i].planes[k];
      looks[plane_base[i] + k] = faceLook(p.head<3>(), world_);
      dist_l[plane_base[i] + k] = p[3] - p.head<3>().dot(origin_left);
      dist_r[plane_base[i] + k] = p[3] - p.head<3>().dot(origin_right);
    }
  }
  std::array<FaceLook, 6> room_looks;  // axis a, leaving through its low (2a) or high (2a + 1) face
  for (int a = 0; a < 3; ++a) {
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = side == 1 ? -1.0 : 1.0;
      room_looks[static_cast<std::size_t>(2 * a + side)] = faceLook(n, world_);
    }
  }

  const Eigen::Vector3d room_lo(world_.x_min_m, world_.y_min_m, 0.0), room_hi(world_.x_max_m, world_.y_max_m, world_.wall_height_m);
  // Both cameras' rays through one pixel: the same direction from two centres.
  const auto traceStereo = [&](const Eigen::Vector3d& d, std::size_t tile, Hit& hit_l, Hit& hit_r) {
    // Inside the room box, a ray leaves it through the nearest face ahead: floor, a wall or the ceiling.
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) continue;
      const double inv = 1.0 / d[a], bound = d[a] > 0 ? room_hi[a] : room_lo[a];
      const FaceLook* look = &room_looks[static_cast<std::size_t>(2 * a + (d[a] > 0 ? 1 : 0))];
      const Material material = a == 2 && d[a] < 0 ? Material::kConcrete : Material::kPaint;
      for (const auto& [o, hit] : {std::pair<const Eigen::Vector3d&, Hit&>{origin_left, hit_l},
                                   std::pair<const Eigen::Vector3d&, Hit&>{origin_right, hit_r}}) {
        const double t = (bound - o[a]) * inv;
        if (t > 0 && t < hit.t) {
          hit.t = t;
          hit.look = look;
          hit.normal = Eigen::Vector3d::Zero();
          hit.normal[a] = d[a] > 0 ? -1.0 : 1.0;
          hit.material = material;
        }
      }
    }
    for (int i : tile_solids[tile]) {
      const auto k = static_cast<std::size_t>(i);
      intersectSolidStereo(d, world_.solids[k], &dist_l[plane_base[k]], &dist_r[plane_base[k]], &looks[plane_base[k]],
                           hit_l, hit_r);
    }
    for (int i : tile_cylinders[tile]) {
      intersectCylinder(origin_left, d, world_.cylinders[static_cast<std::size_t>(i)], hit_l);
      intersectCylinder(origin_right, d, world_.cylinders[static_cast<std::size_t>(i)], hit_r);
    }
  };
  // What shading needs of the point a ray hits: its texture coordinates, the footprint of a pixel
  // there (for band-limiting the texture) and its light.
  struct SurfaceSample {
    double s = 0, q = 0, footprint = 0, light = 0;
    Material material = Material::kConcrete;
    bool hit = false;
  };
  const double footprint_per_m = 1.5 / g.focal_px;
  const auto sampleAt = [&](const Hit& hit, const Eigen::Vector3d& at, double z) {
    const FaceLook look = hit.look != nullptr ? *hit.look : faceLook(hit.normal, world_);
    const Eigen::Vector3d p = at - Eigen::Vector3d(hit.moved_m.x(), hit.moved_m.y(), 0.0);
    return SurfaceSample{look.horizontal ? p.x() : p.dot(look.tangent), look.horizontal ? p.y() : p.z(),
                         z * footprint_per_m, look.light, hit.material, true};
  };
  // Brightness from the texture's value there.
  const auto shade = [&](const SurfaceSample& x, double value) {
    if (!x.hit) return 0.0;
    const auto m = static_cast<std::size_t>(x.material);
    if (x.material == Material::kWood) value = 0.65 * value + 0.35 * (0.5 + 0.5 * std::sin(30.0 * x.s + 6.0 * value));
    if (x.material == Material::kTile) {
      const double js = std::abs(x.s - std::round(x.s / 0.3) * 0.3), jq = std::abs(x.q - std::round(x.q / 0.3) * 0.3);
      if (std::min(js, jq) < 0.006 && x.footprint < 0.02) value *= 0.6;
    }
    const double contrast = kLooks[m].contrast * world_.texture_contrast;
    const double albedo = std::min(std::max(0.55 + contrast * (value - 0.5), 0.05), 1.0);
    return albedo * x.light;
  };
  const auto toGrey = [](double value01, double noise) {
    return static_cast<std::uint8_t>(static_cast<int>(std::min(std::max(value01 * 255.0 + noise + 0.5, 0.0), 255.0)));
  };

  // Sensor noise: a fixed table of independent Gaussian samples read in order from a seeded offset
  // (deterministic per seed, exactly Gaussian, much cheaper than a Box-Muller per pixel, and read in
  // order so that the 4 MB table streams through the cache instead of missing it at every pixel).
  Rng rng(noise_seed);
  const std::vector<float>& gauss = noiseTable();
  const std::size_t mask = gauss.size() - 1;
  std::size_t at = rng.nextU64() & mask;
  const auto noise = [&] {
    at = (at + 1) & mask;
    return camera_.noise_sigma * gauss[at];
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto fresh = [&](auto& image, auto fill) {
    if (image.width() != w || image.height() != h) image = std::decay_t<decltype(image)>(w, h, fill);
    else std::fill(image.pixels().begin(), image.pixels().end(), fill);
  };
  fresh(out.left, std::uint8_t{0});
  fresh(out.right, std::uint8_t{0});
  if (options_.colour) fresh(out.left_colour, Rgb8{});
  else out.left_colour = ImageRgb8();
  fresh(out.disparity, nan);
  fresh(out.depth, nan);
  // A row at a time, in three passes: trace both views, sample the textures (independent calls
  // that the CPU overlaps), then shade, add the noise and store.
  std::vector<SurfaceSample> samples(static_cast<std::size_t>(2 * w));  // left, right, per column
  std::vector<double> texel(samples.size());
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t tile = static_cast<std::size_t>((v / kTile) * tiles_x + u / kTile);
      const Eigen::Vector3d dir = R * Eigen::Vector3d((u - g.cx_px) / g.focal_px, (v - g.cy_px) / g.focal_px, 1.0);
      Hit l, r;
      traceStereo(dir, tile, l, r);
      SurfaceSample& sl = samples[static_cast<std::size_t>(2 * u)];
      SurfaceSample& sr = samples[static_cast<std::size_t>(2 * u + 1)];
      sl = SurfaceSample{};
      sr = SurfaceSample{};
      if (std::isfinite(l.t)) {
        sl = sampleAt(l, origin_left + l.t * dir, l.t);  // t is the camera z: dir has unit z in the camera frame
        out.depth(u, v) = static_cast<float>(l.t);
        out.disparity(u, v) = static_cast<float>(g.disparityFromDepth(l.t));
      }
      if (std::isfinite(r.t)) sr = sampleAt(r, origin_right + r.t * dir, r.t);
    }
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const SurfaceSample& x = samples[k];
      texel[k] = x.hit ? textures[static_cast<std::size_t>(x.material)].at(x.s, x.q, x.footprint) : 0.0;
    }
    for (int u = 0; u < w; ++u) {
      const auto k = static_cast<std::size_t>(2 * u);
      const double value = shade(samples[k], texel[k]);
      out.left(u, v) = toGrey(value, noise());
      if (options_.colour) {
        const Rgb8 tint = kLooks[static_cast<std::size_t>(samples[k].material)].tint;
        out.left_colour(u, v) = Rgb8{toGrey(value * tint.r / 255.0, 0), toGrey(value * tint.g / 255.0, 0),
                                     toGrey(value * tint.b / 255.0, 0)};
      }
      out.right(u, v) = toGrey(camera_.right_gain * shade(samples[k + 1], texel[k + 1]), noise());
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
