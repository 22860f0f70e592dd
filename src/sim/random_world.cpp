#include "stereonav/sim/random_world.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {
namespace {

constexpr Difficulty kDifficulties[] = {Difficulty::kEasy, Difficulty::kDefault, Difficulty::kHard, Difficulty::kTrap,
                                        Difficulty::kCrowd};

std::string_view nameOf(Difficulty d) {
  switch (d) {
    case Difficulty::kEasy: return "easy";
    case Difficulty::kHard: return "hard";
    case Difficulty::kTrap: return "trap";
    case Difficulty::kCrowd: return "crowd";
    case Difficulty::kDefault: break;
  }
  return "default";
}

}  // namespace

std::optional<RandomWorldSpec> parseRandomWorldSpec(std::string_view text) {
  if (!text.starts_with("random:")) return std::nullopt;
  std::string_view rest = text.substr(7);
  RandomWorldSpec spec;
  const auto colon = rest.find(':');
  const std::string seed(rest.substr(0, colon));
  try {
    std::size_t used = 0;
    spec.seed = std::stoull(seed, &used);
    if (used != seed.size()) throw std::invalid_argument(seed);
  } catch (const std::exception&) {
    throw Error(fmt::format("world '{}': the seed '{}' is not a non-negative integer ({})", text, seed, kRandomWorldSyntax));
  }
  if (colon != std::string_view::npos) {
    const std::string_view d = rest.substr(colon + 1);
    const auto known = std::find_if(std::begin(kDifficulties), std::end(kDifficulties),
                                    [&](Difficulty k) { return nameOf(k) == d; });
    if (known == std::end(kDifficulties)) {
      throw Error(fmt::format("world '{}': difficulty '{}' must be easy, default, hard, trap or crowd", text, d));
    }
    spec.difficulty = *known;
  }
  return spec;
}

namespace {

struct Counts {
  int boxes, cylinders, tables, ramps, ferrous;
};

Counts countsFor(Difficulty d) {
  switch (d) {
    case Difficulty::kEasy: return {3, 1, 0, 0, 1};
    case Difficulty::kHard: return {10, 4, 2, 1, 4};
    case Difficulty::kTrap: return {3, 1, 0, 0, 1};  // around the trap (trapWalls)
    case Difficulty::kCrowd: return {5, 2, 1, 1, 2};  // and the people
    default: return {6, 2, 1, 1, 2};
  }
}

/// One wall from a to b (world frame), `height_m` tall, of textured wood (the trap is a test of the
/// planner, not of the matcher on plain paint).
std::string wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double height_m, std::string_view name) {
  return fmt::format("  - wall: {{name: {}, from: [{:.2f}, {:.2f}], to: [{:.2f}, {:.2f}], height: {:.2f}, material: wood}}\n",
                     name, a.x(), a.y(), b.x(), b.y(), height_m);
}

/// The traps of Difficulty::kTrap, across the straight line from start to goal (a reactive planner
/// drives into them): a U-shaped pen or a dead-end corridor whose mouth faces the start, and, for
/// half the seeds, a wall across the room with a single doorway off that line, between the trap and
/// the goal. Every wall is kept in `placed` (discs along it), so the clutter stays clear of it.
std::string trapWalls(Rng& rng, const Eigen::Vector2d& start, const Eigen::Vector2d& goal, double sy,
                      std::vector<Eigen::Vector3d>& placed) {
  std::string y;
  const auto keep = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.3));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / std::max(1, n));
      placed.emplace_back(p.x(), p.y(), 0.1);
    }
  };
  const auto add = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double h, std::string_view name) {
    y += wall(a, b, h, name);
    keep(a, b);
  };
  const bool corridor = rng.uniform() < 0.4;
  const double width = corridor ? rng.uniform(0.9, 1.1) : rng.uniform(1.6, 2.4);   // inside
  const double depth = corridor ? rng.uniform(2.2, 3.0) : rng.uniform(1.3, 2.0);
  const double back_x = rng.uniform(4.6, 5.6);  // the closed end, towards the goal
  const double height = rng.uniform(0.5, 1.0);
  // Centred on the start-goal line where it crosses the back wall, within the room.
  const double t = (back_x - start.x()) / (goal.x() - start.x());
  const double cy = std::clamp(start.y() + t * (goal.y() - start.y()), 0.5 * width + 0.9, sy - 0.5 * width - 0.9);
  const Eigen::Vector2d back_lo(back_x, cy - 0.5 * width), back_hi(back_x, cy + 0.5 * width);
  const Eigen::Vector2d mouth_lo(back_x - depth, cy - 0.5 * width), mouth_hi(back_x - depth, cy + 0.5 * width);
  const char* what = corridor ? "dead-end corridor" : "pen";
  add(back_lo, back_hi, height, fmt::format("{} back", what));
  add(mouth_lo, back_lo, height, fmt::format("{} side", what));
  add(mouth_hi, back_hi, height, fmt::format("{} side", what));
  if (rng.uniform() < 0.5) {  // a wall across the room with one doorway, away from the line
    const double x = rng.uniform(back_x + 1.0, std::min(back_x + 1.8, goal.x() - 1.0));
    const double door = rng.uniform(0.8, 1.0);
    const double line_y = start.y() + (x - start.x()) / (goal.x() - start.x()) * (goal.y() - start.y());
    // The doorway lies at least 1.2 m off the line, on the side with room for it.
    const bool up = line_y < 0.5 * sy;
    const double lo = up ? std::min(line_y + 1.2, sy - door - 0.3) : 0.3, hi = up ? sy - door - 0.3 : std::max(0.3, line_y - 1.2 - door);
    const double d0 = rng.uniform(lo, std::max(lo, hi));
    add({x, 0.05}, {x, d0}, height, "wall");
    add({x, d0 + door}, {x, sy - 0.05}, height, "wall");
  }
  return y;
}

/// Two to four people of Difficulty::kCrowd: most walk to and fro across the room (across the
/// robot's way from start to goal), the others round a loop of three points. Every 10 cm of a way
/// keeps 0.2 m beyond a person's radius from the discs in `placed` (the clutter, start and goal).
std::string people(Rng& rng, double sx, double sy, const std::vector<Eigen::Vector3d>& placed) {
  constexpr double kRadiusM = 0.25, kMarginM = 0.2;
  const auto clear = [&](const std::vector<Eigen::Vector2d>& path) {
    for (std::size_t k = 0; k < path.size(); ++k) {
      const Eigen::Vector2d a = path[k], b = path[(k + 1) % path.size()];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
      for (int s = 0; s <= n; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / n);
        for (const auto& q : placed)
          if ((p - q.head<2>()).norm() < q.z() + kRadiusM + kMarginM) return false;
      }
    }
    return true;
  };
  std::string y;
  std::vector<Eigen::Vector2d> starts;
  const int count = 2 + static_cast<int>(rng.nextU64() % 3);
  int walking = 0;
  for (int tries = 0; tries < 1000 && walking < count; ++tries) {
    std::vector<Eigen::Vector2d> path;
    if (rng.uniform() < 0.7) {  // across the room, to and fro
      const double x = rng.uniform(2.5, sx - 2.5), lean = rng.uniform(-1.0, 1.0);
      path = {{x - lean, rng.uniform(0.9, 2.0)}, {x + lean, rng.uniform(sy - 2.0, sy - 0.9)}};
    } else {
      for (int k = 0; k < 3; ++k) path.emplace_back(rng.uniform(2.0, sx - 2.0), rng.uniform(0.9, sy - 0.9));
    }
    const double speed = rng.uniform(0.5, 1.2);
    // People do not see each other (they walk through one another); their walks start apart.
    const bool apart = std::all_of(starts.begin(), starts.end(), [&](const Eigen::Vector2d& q) { return (q - path[0]).norm() > 1.5; });
    if (!apart || !clear(path)) continue;
    starts.push_back(path[0]);
    std::string points;
    for (const auto& p : path) points += fmt::format("{}[{:.2f}, {:.2f}]", points.empty() ? "" : ", ", p.x(), p.y());
    y += fmt::format("  - person: {{name: person {}, path: [{}], speed: {:.2f}}}\n", ++walking, points, speed);
  }
  // Too cluttered for two walks: the layout is drawn again.
  if (walking < 2) throw Error("random crowd world: no room for two people");
  return y;
}

std::string layout(const RandomWorldSpec& spec, std::uint64_t attempt) {
  Rng rng(spec.seed * 1000003ull + attempt * 7919ull + static_cast<std::uint64_t>(spec.difficulty));
  const double sx = 10.0, sy = 8.0;
  const double start_y = rng.uniform(1.0, sy - 1.0), goal_y = rng.uniform(1.0, sy - 1.0);
  std::string y = fmt::format(
      "# generated: random:{}:{} (attempt {})\nname: random_{}\nbounds: [0, 0, {}, {}]\ntexture: {{seed: {}}}\n"
      "start: {{x: 0.8, y: {:.2f}, yaw_deg: 0}}\ngoal: {{x: {:.2f}, y: {:.2f}}}\nobjects:\n",
      spec.seed, nameOf(spec.difficulty), attempt, spec.seed, sx, sy, spec.seed % 1000 + 1, start_y, sx - 0.8, goal_y);
  std::vector<Eigen::Vector3d> placed;  // x, y, radius: keep objects apart and off start and goal
  placed.emplace_back(0.8, start_y, 0.6);
  placed.emplace_back(sx - 0.8, goal_y, 0.6);
  if (spec.difficulty == Difficulty::kTrap) y += trapWalls(rng, {0.8, start_y}, {sx - 0.8, goal_y}, sy, placed);
  const auto place = [&](double radius, double margin) -> Eigen::Vector2d {
    for (int tries = 0; tries < 200; ++tries) {
      const Eigen::Vector2d p(rng.uniform(1.8, sx - 1.8), rng.uniform(margin, sy - margin));
      bool ok = true;
      for (const auto& q : placed) ok &= (p - q.head<2>()).norm() > radius + q.z() + 0.45;
      if (ok) {
        placed.emplace_back(p.x(), p.y(), radius);
        return p;
      }
    }
    return Eigen::Vector2d(-100, -100);  // no room: skipped below
  };
  const Counts c = countsFor(spec.difficulty);
  const char* materials[] = {"wood", "fabric", "concrete", "tile"};
  for (int i = 0; i < c.boxes; ++i) {
    const double w = rng.uniform(0.3, 0.9), d = rng.uniform(0.3, 0.9), h = rng.uniform(0.25, 1.2);
    const Eigen::Vector2d p = place(0.5 * std::hypot(w, d), 0.6);
    if (p.x() < 0) continue;
    y += fmt::format("  - box: {{center: [{:.2f}, {:.2f}], size: [{:.2f}, {:.2f}, {:.2f}], yaw_deg: {:.0f}, material: {}}}\n",
                     p.x(), p.y(), w, d, h, rng.uniform(-90, 90), materials[rng.nextU64() % 4]);
  }
  for (int i = 0; i < c.cylinders; ++i) {
    const double r = rng.uniform(0.12, 0.3);
    const Eigen::Vector2d p = place(r, 0.6);
    if (p.x() < 0) continue;
    y += fmt::format("  - cylinder: {{center: [{:.2f}, {:.2f}], radius: {:.2f}, height: {:.2f}}}\n", p.x(), p.y(), r,
                     rng.uniform(0.4, 1.5));
  }
  for (int i = 0; i < c.tables; ++i) {
    const double w = rng.uniform(0.8, 1.5), d = rng.uniform(0.6, 1.0);
    const Eigen::Vector2d p = place(0.5 * std::hypot(w, d), 0.8);
    if (p.x() < 0) continue;
    const double h = rng.uniform() < 0.5 ? rng.uniform(0.35, 0.5) : rng.uniform(0.75, 0.95);  // too low, or high enough
    y += fmt::format("  - table: {{center: [{:.2f}, {:.2f}], size: [{:.2f}, {:.2f}], height: {:.2f}}}\n", p.x(), p.y(),
                     w, d, h);
  }
  for (int i = 0; i < c.ramps; ++i) {
    const Eigen::Vector2d p = place(1.6, 1.2);
    if (p.x() < 0) continue;
    y += fmt::format("  - ramp: {{center: [{:.2f}, {:.2f}], yaw_deg: {:.0f}, slope_deg: {:.1f}, length: 1.0, width: 1.2, "
                     "top_length: 0.6}}\n",
                     p.x(), p.y(), rng.uniform() < 0.5 ? 0.0 : 180.0, rng.uniform(5, 10));
  }
  if (spec.difficulty == Difficulty::kCrowd) y += people(rng, sx, sy, placed);
  for (int i = 0; i < c.ferrous; ++i) {  // iron cabinets against the north or south wall
    const double x = rng.uniform(2.0, sx - 2.0);
    const bool north = rng.uniform() < 0.5;
    y += fmt::format("  - box: {{name: iron cabinet {}, center: [{:.2f}, {:.2f}], size: [0.8, 0.45, 1.6], material: metal, "
                     "ferrous: {{strength: {:.1f}, radius: 0.5}}}}\n",
                     i + 1, x, north ? sy - 0.25 : 0.25, rng.uniform(4, 10));
  }
  return y;
}

}  // namespace

std::string randomWorldYaml(const RandomWorldSpec& spec) {
  const RobotGeometry robot;
  for (std::uint64_t attempt = 0; attempt < 100; ++attempt) {
    try {
      std::string text = layout(spec, attempt);
      const World w = parseWorld(text, "random");
      if (goalReachable(w, robot)) return text;
    } catch (const Error&) {
      // a start or goal too close to an object, or no room for the people: draw again
    }
  }
  throw Error(fmt::format("random:{}: no reachable layout in 100 attempts (report this seed)", spec.seed));
}

}  // namespace stereonav::sim
