#pragma once
// A simulated 3D world (world frame: x east, y north, z up, metres): a textured floor with ramps and
// sills, walls, boxes, cylinders, tables (overhangs on thin legs), and ferrous objects that bend the
// magnetic field. Described in YAML (docs/worlds.md), compiled into convex solids for rendering,
// collision and ground truth.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stereonav/core/pose.hpp"

namespace stereonav::sim {

/// Surface families for the renderer's procedural textures.
enum class Material { kConcrete, kWood, kPaint, kFabric, kMetal, kTile };
std::string_view toString(Material m);
std::optional<Material> materialFromString(std::string_view s);

/// A ferrous object's effect on the compass: a dipole-like disturbance of `strength` (in units of
/// the earth's horizontal field at the object's surface), falling off as (radius / distance)^3.
struct Magnetic {
  double strength = 0.0;
  double radius_m = 0.5;  ///< the object's effective size: full strength at this distance
};

/// How a solid treats the robot: obstacles stop it; drivable solids (ramps, sills) carry it.
enum class SolidRole { kObstacle, kDrivable };

/// A convex solid: the points p with n . p <= d for every plane (n, d).
struct Solid {
  std::vector<Eigen::Vector4d> planes;  ///< (n_x, n_y, n_z, d), n outward and unit length
  Eigen::AlignedBox3d bounds;
  std::vector<Eigen::Vector2d> footprint;  ///< outline on the ground, counter-clockwise (convex)
  Material material = Material::kConcrete;
  SolidRole role = SolidRole::kObstacle;
  int object = -1;  ///< index into World::objects (for reports)
};

/// A vertical cylinder.
struct CylinderSolid {
  Eigen::Vector2d centre;
  double radius_m = 0, z_bottom_m = 0, z_top_m = 0;
  Material material = Material::kMetal;
  int object = -1;
  /// How far the cylinder has moved since its texture was laid on it (a walking person's texture
  /// moves with the person); zero for what stands still.
  Eigen::Vector2d moved_m = Eigen::Vector2d::Zero();
};

/// A person walking round a loop of waypoints at a steady speed (beyond the paper: moving
/// obstacles). The loop closes from the last point back to the first, so two points are walked to
/// and fro. The simulator renders a person as a fabric cylinder and moves it every physics step; a
/// person who would touch the robot stops until the way is free (SimulatedRobotIO). Static ground
/// truth (the shortest path, map-eval's traversability) leaves people out.
struct Person {
  std::string label;
  std::vector<Eigen::Vector2d> path;  ///< at least two waypoints, world frame [m]
  double speed_mps = 0.8;
  double radius_m = 0.25;
  double height_m = 1.7;
  double loopLength() const;
  /// Where the person is after walking `walked_m` from the first waypoint (round the loop).
  Eigen::Vector2d positionAt(double walked_m) const;
};

/// One element of the world file, as written (kept for drawing and reports).
struct WorldObject {
  std::string kind;   ///< box, cylinder, wall, table, ramp, sill
  std::string label;  ///< the file's optional name for it, else "<kind> <n>"
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> footprint;  ///< outline on the ground (for top views)
  double height_m = 0;
  std::optional<Magnetic> magnetic;
};

struct World {
  std::string name;
  std::string source;  ///< file path or "builtin:<name>", for messages
  double x_min_m = 0, y_min_m = 0, x_max_m = 8, y_max_m = 6;
  double wall_height_m = 2.2;
  std::uint64_t texture_seed = 1;
  double texture_contrast = 1.0;  ///< 0..2: scales every texture's contrast
  double ambient = 0.45;          ///< share of light that does not depend on the surface orientation
  Eigen::Vector3d light_direction = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  Pose2 start;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double magnetic_declination_rad = 0.0;

  std::vector<WorldObject> objects;
  std::vector<Solid> solids;
  std::vector<CylinderSolid> cylinders;
  std::vector<Person> people;  ///< they move: not in solids or cylinders (SimulatedRobotIO adds them)

  /// Height of the drivable surface (floor, ramps, sills) at (x, y) [m].
  double groundHeight(double x_m, double y_m) const;
  bool inside(double x_m, double y_m) const { return x_m > x_min_m && x_m < x_max_m && y_m > y_min_m && y_m < y_max_m; }
};

/// Parses a world file (YAML). Throws Error naming `source_name`, the line and the key.
World parseWorld(std::string_view yaml_text, const std::string& source_name);
/// Loads a world by name ("room", "corridor", "table_ramp", "ferrous": compiled in), or by path.
World loadWorld(const std::string& name_or_path);
/// The names of the compiled-in worlds.
std::vector<std::string> builtinWorldNames();
/// The YAML text of a compiled-in world, or nullopt.
std::optional<std::string_view> builtinWorldText(std::string_view name);

}  // namespace stereonav::sim
