// World files (docs/worlds.md): parsing with yaml-cpp, checked key by key, and compilation of the
// described objects into convex solids.
#include "stereonav/sim/world.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/text_file.hpp"
#include "stereonav/io/yaml_reader.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::sim {
namespace {

constexpr double kMaxWorldSideM = 200.0;          ///< a world's largest side
constexpr double kMaxWorldCoordinateM = 10000.0;  ///< and how far from the origin it may lie
constexpr std::size_t kMaxWorldObjects = 10000;
constexpr std::size_t kMaxPathPoints = 100;  ///< a person's waypoints
constexpr double kMaxWalkChecks = 5e7;  ///< people's walks x solids: under a second of checking
constexpr double kPersonStartClearanceM = 0.5;  ///< a person's first waypoint from the robot's start, beyond its radius
constexpr std::pair<Material, std::string_view> kMaterials[] = {
    {Material::kConcrete, "concrete"}, {Material::kWood, "wood"},   {Material::kPaint, "paint"},
    {Material::kFabric, "fabric"},     {Material::kMetal, "metal"}, {Material::kTile, "tile"}};
}  // namespace

std::string_view toString(Material m) {
  for (const auto& [mat, name] : kMaterials)
    if (mat == m) return name;
  return "concrete";
}

std::optional<Material> materialFromString(std::string_view s) {
  for (const auto& [mat, name] : kMaterials)
    if (name == s) return mat;
  return std::nullopt;
}

double Person::loopLength() const {
  double length = 0;
  for (std::size_t i = 0; i < path.size(); ++i) length += (path[(i + 1) % path.size()] - path[i]).norm();
  return length;
}

Eigen::Vector2d Person::positionAt(double walked_m) const {
  const double loop = loopLength();
  if (path.size() < 2 || !(loop > 0) || !std::isfinite(walked_m)) return path.empty() ? Eigen::Vector2d::Zero() : path.front();
  double along = std::fmod(walked_m, loop);
  if (along < 0) along += loop;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector2d a = path[i], b = path[(i + 1) % path.size()];
    const double leg = (b - a).norm();
    if (along <= leg && leg > 0) return a + (along / leg) * (b - a);
    along -= leg;
  }
  return path.front();
}

double World::groundHeight(double x, double y) const {
  double ground = 0.0;
  for (const Solid& s : solids) {
    if (s.role != SolidRole::kDrivable || x < s.bounds.min().x() || x > s.bounds.max().x() ||
        y < s.bounds.min().y() || y > s.bounds.max().y()) {
      continue;
    }
    double top = std::numeric_limits<double>::infinity(), bottom = -top;
    bool inside = true;
    for (const Eigen::Vector4d& p : s.planes) {
      const double rest = p[3] - p[0] * x - p[1] * y;
      if (p[2] > 1e-9) top = std::min(top, rest / p[2]);
      else if (p[2] < -1e-9) bottom = std::max(bottom, rest / p[2]);
      else if (rest < 0) inside = false;
    }
    if (inside && top >= bottom) ground = std::max(ground, top);
  }
  return ground;
}

namespace {

using Reader = io::YamlReader;

Material material(const Reader& rd, const YAML::Node& map, std::string_view context, Material fallback) {
  const YAML::Node n = map["material"];
  if (!n) return fallback;
  const std::string name = rd.text(map, context, "material", "");
  const auto m = materialFromString(name);
  if (!m) rd.fail(n, fmt::format("{}.material", context), fmt::format("'{}': use concrete, wood, paint, fabric, metal or tile", name));
  return *m;
}

/// A vertical prism over an oriented rectangle: centre, half sizes along its own axes, yaw, z range.
Solid orientedBox(Eigen::Vector2d c, double half_x, double half_y, double yaw, double z0, double z1, Material m,
                  SolidRole role, int object) {
  Solid s;
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  const auto side = [&](Eigen::Vector2d n, double half) {
    s.planes.emplace_back(n.x(), n.y(), 0.0, n.dot(c) + half);
  };
  side(ax, half_x);
  side(-ax, half_x);
  side(ay, half_y);
  side(-ay, half_y);
  s.planes.emplace_back(0, 0, 1, z1);
  s.planes.emplace_back(0, 0, -1, -z0);
  for (int i : {-1, 1})
    for (int j : {-1, 1}) {
      const Eigen::Vector2d corner = c + i * half_x * ax + j * half_y * ay;
      s.bounds.extend(Eigen::Vector3d(corner.x(), corner.y(), z0));
      s.bounds.extend(Eigen::Vector3d(corner.x(), corner.y(), z1));
    }
  s.footprint = {c - half_x * ax - half_y * ay, c + half_x * ax - half_y * ay, c + half_x * ax + half_y * ay,
                 c - half_x * ax + half_y * ay};
  s.material = m;
  s.role = role;
  s.object = object;
  return s;
}

std::vector<Eigen::Vector2d> rectangle(Eigen::Vector2d c, double half_x, double half_y, double yaw) {
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
  return {c - half_x * ax - half_y * ay, c + half_x * ax - half_y * ay, c + half_x * ax + half_y * ay,
          c - half_x * ax + half_y * ay};
}

/// A wedge rising along +s from height 0 at s = s0 to `rise` at s = s1, width 2 * half_w.
Solid wedge(Eigen::Vector2d c, double yaw, double s0, double s1, double half_w, double rise, Material m, int object) {
  const Eigen::Vector2d as(std::cos(yaw), std::sin(yaw)), at(-std::sin(yaw), std::cos(yaw));
  Solid s;
  const double slope = rise / (s1 - s0);
  // top: z <= slope * (s - s0)  <=>  -slope * s . p + z <= -slope * (s0 + as . c)
  Eigen::Vector3d n(-slope * as.x(), -slope * as.y(), 1.0);
  const double len = n.norm();
  s.planes.emplace_back(n.x() / len, n.y() / len, n.z() / len, -slope * (s0 + as.dot(c)) / len);
  s.planes.emplace_back(0, 0, -1, 0);
  s.planes.emplace_back(as.x(), as.y(), 0, as.dot(c) + s1);
  s.planes.emplace_back(-as.x(), -as.y(), 0, -(as.dot(c) + s0));
  s.planes.emplace_back(at.x(), at.y(), 0, at.dot(c) + half_w);
  s.planes.emplace_back(-at.x(), -at.y(), 0, -at.dot(c) + half_w);
  for (double sv : {s0, s1})
    for (double tv : {-half_w, half_w}) {
      const Eigen::Vector2d p = c + sv * as + tv * at;
      s.bounds.extend(Eigen::Vector3d(p.x(), p.y(), 0.0));
      s.bounds.extend(Eigen::Vector3d(p.x(), p.y(), rise));
    }
  s.footprint = {c + s0 * as - half_w * at, c + s1 * as - half_w * at, c + s1 * as + half_w * at,
                 c + s0 * as + half_w * at};
  s.material = m;
  s.role = SolidRole::kDrivable;
  s.object = object;
  return s;
}

/// A person: a loop of waypoints, checked against the bounds and the static obstacles once they
/// are all parsed (parseWorld).
void parsePerson(const Reader& rd, const YAML::Node& n, const std::string& ctx, World& w, int index) {
  rd.allowKeys(n, ctx, {"name", "path", "speed", "radius", "height"});
  Person p;
  p.label = rd.text(n, ctx, "name", fmt::format("person {}", index + 1));
  const YAML::Node path = rd.required(n, ctx, "path");
  if (!path.IsSequence() || path.size() < 2 || path.size() > kMaxPathPoints) {
    rd.fail(path, ctx + ".path", fmt::format("expected a list of 2 to {} waypoints [x, y]", kMaxPathPoints));
  }
  for (std::size_t i = 0; i < path.size(); ++i) {
    const std::string at = fmt::format("{}.path[{}]", ctx, i);
    if (!path[i].IsSequence() || path[i].size() != 2) rd.fail(path[i], at, "expected a waypoint [x, y]");
    p.path.emplace_back(rd.number(path[i][0], at), rd.number(path[i][1], at));
  }
  p.speed_mps = rd.positive(n, ctx, "speed", 0.8, 3.0);
  p.radius_m = rd.positive(n, ctx, "radius", 0.25, 1.0);
  p.height_m = rd.positive(n, ctx, "height", 1.7, 2.5);
  if (!(p.loopLength() > 0.1)) rd.fail(path, ctx + ".path", "the waypoints must span more than 0.1 m");
  w.people.push_back(std::move(p));
}

void parseObject(const Reader& rd, const YAML::Node& entry, World& w, int index) {
  if (!entry.IsMap() || entry.size() != 1) {
    rd.fail(entry, fmt::format("objects[{}]", index), "expected one of box, cylinder, wall, table, ramp, sill, person");
  }
  if (!entry.begin()->first.IsScalar()) {
    rd.fail(entry, fmt::format("objects[{}]", index), "expected one of box, cylinder, wall, table, ramp, sill, person as the key");
  }
  const std::string kind = entry.begin()->first.Scalar();
  const YAML::Node n = entry.begin()->second;
  const std::string ctx = fmt::format("objects[{}].{}", index, kind);
  if (kind == "person") {
    parsePerson(rd, n, ctx, w, index);
    return;
  }
  WorldObject obj;
  obj.kind = kind;
  obj.label = rd.text(n, ctx, "name", fmt::format("{} {}", kind, index + 1));
  if (const YAML::Node f = n["ferrous"]) {
    rd.allowKeys(f, ctx + ".ferrous", {"strength", "radius"});
    obj.magnetic = Magnetic{rd.positive(f, ctx + ".ferrous", "strength", std::nullopt, 100.0),
                            rd.positive(f, ctx + ".ferrous", "radius", 0.5, 20.0)};
  }
  const int oi = static_cast<int>(w.objects.size());
  if (kind == "box") {
    rd.allowKeys(n, ctx, {"name", "center", "size", "yaw_deg", "material", "ferrous"});
    const Eigen::Vector2d c = rd.vector(n, ctx, "center", 2);
    const Eigen::Vector3d size = rd.vector(n, ctx, "size", 3);
    if ((size.array() <= 0).any()) rd.fail(n["size"], ctx + ".size", "every size must be > 0");
    const double yaw = degToRad(rd.number(n, ctx, "yaw_deg", 0.0, -360, 360));
    w.solids.push_back(orientedBox(c, size.x() / 2, size.y() / 2, yaw, 0.0, size.z(), material(rd, n, ctx, Material::kWood),
                                   SolidRole::kObstacle, oi));
    obj.centre = c;
    obj.footprint = rectangle(c, size.x() / 2, size.y() / 2, yaw);
    obj.height_m = size.z();
  } else if (kind == "cylinder") {
    rd.allowKeys(n, ctx, {"name", "center", "radius", "height", "material", "ferrous"});
    CylinderSolid cyl;
    cyl.centre = rd.vector(n, ctx, "center", 2);
    cyl.radius_m = rd.positive(n, ctx, "radius", std::nullopt, 10.0);
    cyl.z_top_m = rd.positive(n, ctx, "height", std::nullopt, 10.0);
    cyl.material = material(rd, n, ctx, Material::kMetal);
    cyl.object = oi;
    w.cylinders.push_back(cyl);
    obj.centre = cyl.centre;
    for (int i = 0; i < 24; ++i) {
      const double a = 2 * std::numbers::pi * i / 24;
      obj.footprint.push_back(cyl.centre + cyl.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    obj.height_m = cyl.z_top_m;
  } else if (kind == "wall" || kind == "sill") {
    const bool sill = kind == "sill";
    rd.allowKeys(n, ctx, {"name", "from", "to", sill ? "depth" : "thickness", "height", "material", "ferrous"});
    const Eigen::Vector2d a = rd.vector(n, ctx, "from", 2), b = rd.vector(n, ctx, "to", 2);
    if ((b - a).norm() < 1e-3) rd.fail(n["to"], ctx + ".to", "must differ from 'from'");
    const double t = rd.positive(n, ctx, sill ? "depth" : "thickness", sill ? 0.08 : 0.1, 5.0);
    const double h = rd.positive(n, ctx, "height", sill ? std::nullopt : std::optional<double>(w.wall_height_m), 10.0);
    const Eigen::Vector2d c = 0.5 * (a + b);
    const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x()), half_len = 0.5 * (b - a).norm();
    w.solids.push_back(orientedBox(c, half_len, t / 2, yaw, 0.0, h,
                                   material(rd, n, ctx, sill ? Material::kWood : Material::kPaint),
                                   sill ? SolidRole::kDrivable : SolidRole::kObstacle, oi));
    obj.centre = c;
    obj.footprint = rectangle(c, half_len, t / 2, yaw);
    obj.height_m = h;
  } else if (kind == "table") {
    rd.allowKeys(n, ctx, {"name", "center", "size", "height", "yaw_deg", "top_thickness", "leg_width", "material", "ferrous"});
    const Eigen::Vector2d c = rd.vector(n, ctx, "center", 2), size = rd.vector(n, ctx, "size", 2);
    if ((size.array() <= 0).any()) rd.fail(n["size"], ctx + ".size", "every size must be > 0");
    const double h = rd.positive(n, ctx, "height", std::nullopt, 5.0);
    const double top = rd.positive(n, ctx, "top_thickness", 0.04, h);
    const double leg = rd.positive(n, ctx, "leg_width", 0.05, std::min(size.x(), size.y()) / 2);
    const double yaw = degToRad(rd.number(n, ctx, "yaw_deg", 0.0, -360, 360));
    const Material m = material(rd, n, ctx, Material::kWood);
    w.solids.push_back(orientedBox(c, size.x() / 2, size.y() / 2, yaw, h - top, h, m, SolidRole::kObstacle, oi));
    const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-std::sin(yaw), std::cos(yaw));
    for (int i : {-1, 1})
      for (int j : {-1, 1}) {
        const Eigen::Vector2d lc = c + i * (size.x() / 2 - leg / 2) * ax + j * (size.y() / 2 - leg / 2) * ay;
        w.solids.push_back(orientedBox(lc, leg / 2, leg / 2, yaw, 0.0, h - top, m, SolidRole::kObstacle, oi));
      }
    obj.centre = c;
    obj.footprint = rectangle(c, size.x() / 2, size.y() / 2, yaw);
    obj.height_m = h;
  } else if (kind == "ramp") {
    rd.allowKeys(n, ctx, {"name", "center", "yaw_deg", "slope_deg", "length", "width", "top_length", "material"});
    const Eigen::Vector2d c = rd.vector(n, ctx, "center", 2);
    const double yaw = degToRad(rd.number(n, ctx, "yaw_deg", 0.0, -360, 360));
    const double slope = degToRad(rd.number(n, ctx, "slope_deg", std::nullopt, 0.5, 45));
    const double len = rd.positive(n, ctx, "length", std::nullopt, 20.0), width = rd.positive(n, ctx, "width", std::nullopt, 20.0);
    const double top = rd.number(n, ctx, "top_length", 1.0, 0.0, 20.0);
    const Material m = material(rd, n, ctx, Material::kConcrete);
    const double rise = len * std::tan(slope), total = 2 * len + top;
    const Eigen::Vector2d as(std::cos(yaw), std::sin(yaw));
    w.solids.push_back(wedge(c, yaw, -total / 2, -total / 2 + len, width / 2, rise, m, oi));
    if (top > 0) w.solids.push_back(orientedBox(c, top / 2, width / 2, yaw, 0.0, rise, m, SolidRole::kDrivable, oi));
    w.solids.push_back(wedge(c, yaw + std::numbers::pi, -total / 2, -total / 2 + len, width / 2, rise, m, oi));
    obj.centre = c;
    obj.footprint = rectangle(c, total / 2, width / 2, yaw);
    obj.height_m = rise;
  } else {
    rd.fail(entry.begin()->first, fmt::format("objects[{}]", index),
            fmt::format("unknown object '{}' (expected box, cylinder, wall, table, ramp, sill or person)", kind));
  }
  w.objects.push_back(obj);
}

/// The object whose solid contains (x, y) at robot height, if any.
std::optional<int> obstacleAt(const World& w, Eigen::Vector2d p, double clearance_m) {
  for (const Solid& s : w.solids) {
    if (s.role != SolidRole::kObstacle) continue;
    bool inside = true;
    for (const Eigen::Vector4d& pl : s.planes) {
      if (std::abs(pl[2]) > 1e-9) continue;
      if (pl[0] * p.x() + pl[1] * p.y() > pl[3] + clearance_m) inside = false;
    }
    if (inside && s.bounds.min().z() < 0.5) return s.object;
  }
  for (const CylinderSolid& c : w.cylinders)
    if ((c.centre - p).norm() < c.radius_m + clearance_m) return c.object;
  return std::nullopt;
}

}  // namespace

World parseWorld(std::string_view text, const std::string& source) {
  const Reader rd("world", source);
  return rd.guard([&] {
    const YAML::Node root = rd.load(text);
    if (!root.IsMap()) rd.fail(root, "world", "expected a map of keys (name, bounds, start, goal, objects, ...)");
    rd.allowKeys(root, "world",
                 {"name", "bounds", "wall_height", "texture", "lighting", "magnetic_declination_deg", "start", "goal",
                  "objects"});
    World w;
    w.source = source;
    w.name = rd.text(root, "world", "name", std::filesystem::path(source).stem().string());
    const Eigen::VectorXd b = rd.vector(root, "world", "bounds", 4);
    w.x_min_m = b[0];
    w.y_min_m = b[1];
    w.x_max_m = b[2];
    w.y_max_m = b[3];
    if (!(w.x_max_m - w.x_min_m > 1.0 && w.y_max_m - w.y_min_m > 1.0)) {
      rd.fail(root["bounds"], "bounds", "need x_max > x_min + 1 and y_max > y_min + 1 (x_min, y_min, x_max, y_max)");
    }
    // Sized before anything is allocated for it (ground-truth grids, top views): a robot's room or hall.
    if (w.x_max_m - w.x_min_m > kMaxWorldSideM || w.y_max_m - w.y_min_m > kMaxWorldSideM ||
        std::max({std::abs(w.x_min_m), std::abs(w.y_min_m), std::abs(w.x_max_m), std::abs(w.y_max_m)}) >
            kMaxWorldCoordinateM) {
      rd.fail(
          root["bounds"], "bounds",
          fmt::format("the world may span at most {:.0f} m a side within +-{:.0f} m of the origin (got {:g} x {:g} m)",
                      kMaxWorldSideM, kMaxWorldCoordinateM, w.x_max_m - w.x_min_m, w.y_max_m - w.y_min_m));
    }
    w.wall_height_m = rd.positive(root, "world", "wall_height", 2.2, 20.0);
    if (const YAML::Node t = root["texture"]) {
      rd.allowKeys(t, "texture", {"seed", "contrast"});
      w.texture_seed = static_cast<std::uint64_t>(rd.number(t, "texture", "seed", 1.0, 0, 1e12));
      w.texture_contrast = rd.number(t, "texture", "contrast", 1.0, 0.0, 2.0);
    }
    if (const YAML::Node l = root["lighting"]) {
      rd.allowKeys(l, "lighting", {"ambient", "azimuth_deg", "elevation_deg"});
      w.ambient = rd.number(l, "lighting", "ambient", 0.45, 0.0, 1.0);
      const double az = degToRad(rd.number(l, "lighting", "azimuth_deg", 30.0, -360, 360));
      const double el = degToRad(rd.number(l, "lighting", "elevation_deg", 60.0, 5, 90));
      w.light_direction = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    w.magnetic_declination_rad = degToRad(rd.number(root, "world", "magnetic_declination_deg", 0.0, -180, 180));
    const YAML::Node start = rd.required(root, "world", "start");
    rd.allowKeys(start, "start", {"x", "y", "yaw_deg"});
    w.start = Pose2{rd.number(start, "start", "x", std::nullopt), rd.number(start, "start", "y", std::nullopt),
                    degToRad(rd.number(start, "start", "yaw_deg", 0.0, -360, 360))};
    const YAML::Node goal = rd.required(root, "world", "goal");
    rd.allowKeys(goal, "goal", {"x", "y"});
    w.goal = Eigen::Vector2d(rd.number(goal, "goal", "x", std::nullopt), rd.number(goal, "goal", "y", std::nullopt));

    // The outer walls stand just outside the bounds.
    const double t = 0.2, cx = 0.5 * (w.x_min_m + w.x_max_m), cy = 0.5 * (w.y_min_m + w.y_max_m);
    const double hx = 0.5 * (w.x_max_m - w.x_min_m), hy = 0.5 * (w.y_max_m - w.y_min_m);
    for (const auto& [c, half] : {std::pair{Eigen::Vector2d(cx, w.y_min_m - t / 2), Eigen::Vector2d(hx + t, t / 2)},
                                  std::pair{Eigen::Vector2d(cx, w.y_max_m + t / 2), Eigen::Vector2d(hx + t, t / 2)},
                                  std::pair{Eigen::Vector2d(w.x_min_m - t / 2, cy), Eigen::Vector2d(t / 2, hy + t)},
                                  std::pair{Eigen::Vector2d(w.x_max_m + t / 2, cy), Eigen::Vector2d(t / 2, hy + t)}}) {
      w.solids.push_back(
          orientedBox(c, half.x(), half.y(), 0.0, 0.0, w.wall_height_m, Material::kPaint, SolidRole::kObstacle, -1));
    }
    w.solids.push_back(orientedBox(Eigen::Vector2d(cx, cy), hx + t, hy + t, 0.0, w.wall_height_m, w.wall_height_m + 0.1,
                                   Material::kPaint, SolidRole::kObstacle, -1));  // the ceiling
    std::vector<std::size_t> person_entries;  ///< w.people[k] is objects[person_entries[k]]
    if (const YAML::Node objects = root["objects"]) {
      if (!objects.IsSequence()) rd.fail(objects, "objects", "expected a list of objects");
      if (objects.size() > kMaxWorldObjects) {
        rd.fail(objects, "objects",
                fmt::format("{} objects; a world holds at most {} (the renderer tests every ray against each)",
                            objects.size(), kMaxWorldObjects));
      }
      for (std::size_t i = 0; i < objects.size(); ++i) {
        const std::size_t people_before = w.people.size();
        parseObject(rd, objects[i], w, static_cast<int>(i));
        if (w.people.size() > people_before) person_entries.push_back(i);
      }
    }
    const auto placed = [&](const YAML::Node& node, const char* what, Eigen::Vector2d p) {
      if (!w.inside(p.x(), p.y())) {
        rd.fail(node, what,
                fmt::format("({:.2f}, {:.2f}) lies outside the bounds [{}, {}] x [{}, {}]", p.x(), p.y(), w.x_min_m,
                            w.x_max_m, w.y_min_m, w.y_max_m));
      }
      if (const auto hit = obstacleAt(w, p, 0.15)) {
        rd.fail(node, what,
                fmt::format("({:.2f}, {:.2f}) lies inside or within 0.15 m of '{}'", p.x(), p.y(),
                            *hit >= 0 ? w.objects[static_cast<std::size_t>(*hit)].label : "the outer wall"));
      }
    };
    placed(start, "start", Eigen::Vector2d(w.start.x_m, w.start.y_m));
    placed(goal, "goal", w.goal);
    // A person walks round the loop through free space: every 5 cm of it clear of the static
    // obstacles (people do not walk through furniture; the simulator does not steer them round it).
    // Bounded before the walk is checked: each 5 cm sample is tested against every solid.
    double walked_m = 0;
    for (const Person& p : w.people) walked_m += p.loopLength();
    const double checks = (walked_m / 0.05 + static_cast<double>(w.people.size()) * kMaxPathPoints) *
                          static_cast<double>(w.solids.size() + w.cylinders.size());
    if (checks > kMaxWalkChecks) {
      rd.fail(root["objects"], "objects",
              fmt::format("{} people walking {:.0f} m among {} solids: too much to check (at most {:.0e} sample x solid "
                          "tests); shorten the walks or use fewer people or objects",
                          w.people.size(), walked_m, w.solids.size() + w.cylinders.size(), kMaxWalkChecks));
    }
    for (std::size_t person = 0; person < w.people.size(); ++person) {
      const std::size_t i = person_entries[person];
      const Person& p = w.people[person];
      const YAML::Node path = root["objects"][i].begin()->second["path"];
      const double from_start = (p.path.front() - Eigen::Vector2d(w.start.x_m, w.start.y_m)).norm();
      if (from_start < p.radius_m + kPersonStartClearanceM) {
        rd.fail(path[0], fmt::format("objects[{}].person.path[0]", i),
                fmt::format("the walk starts {:.2f} m from the robot's start; it must start at least {:.2f} m away", from_start,
                            p.radius_m + kPersonStartClearanceM));
      }
      for (std::size_t k = 0; k < p.path.size(); ++k) placed(path[k], fmt::format("objects[{}].person.path[{}]", i, k).c_str(), p.path[k]);
      for (std::size_t k = 0; k < p.path.size(); ++k) {
        const Eigen::Vector2d a = p.path[k], b = p.path[(k + 1) % p.path.size()];
        const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
        for (int s = 0; s <= steps; ++s) {
          const Eigen::Vector2d q = a + (static_cast<double>(s) / steps) * (b - a);
          if (const auto hit = obstacleAt(w, q, p.radius_m)) {  // the bounds are convex: the waypoints were checked
            rd.fail(path[k], fmt::format("objects[{}].person.path[{}]", i, k),
                    fmt::format("the walk from ({:.2f}, {:.2f}) to ({:.2f}, {:.2f}) passes within {:.2f} m of '{}'", a.x(), a.y(),
                                b.x(), b.y(), p.radius_m, *hit >= 0 ? w.objects[static_cast<std::size_t>(*hit)].label : "the outer wall"));
          }
        }
      }
    }
    return w;
  });
}

World loadWorld(const std::string& name_or_path) {
  if (const auto text = builtinWorldText(name_or_path)) return parseWorld(*text, "builtin:" + name_or_path);
  if (const auto spec = parseRandomWorldSpec(name_or_path)) return parseWorld(randomWorldYaml(*spec), name_or_path);
  const std::filesystem::path path(name_or_path);
  if (!std::filesystem::exists(path)) {
    std::string names;
    for (const auto& n : builtinWorldNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error(fmt::format("world '{}': no such file and no built-in world of that name (built in: {})",
                            name_or_path, names));
  }
  return parseWorld(io::readTextFileBounded(path, 16u << 20, "world"), path.string());
}

}  // namespace stereonav::sim
