#include "stereonav/sim/random_world.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {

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
    throw Error(fmt::format("world '{}': the seed '{}' is not a non-negative integer (random:SEED[:easy|default|hard])",
                            text, seed));
  }
  if (colon != std::string_view::npos) {
    const std::string_view d = rest.substr(colon + 1);
    if (d == "easy") spec.difficulty = Difficulty::kEasy;
    else if (d == "default") spec.difficulty = Difficulty::kDefault;
    else if (d == "hard") spec.difficulty = Difficulty::kHard;
    else throw Error(fmt::format("world '{}': difficulty '{}' must be easy, default or hard", text, d));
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
    default: return {6, 2, 1, 1, 2};
  }
}

std::string layout(const RandomWorldSpec& spec, std::uint64_t attempt) {
  Rng rng(spec.seed * 1000003ull + attempt * 7919ull + static_cast<std::uint64_t>(spec.difficulty));
  const double sx = 10.0, sy = 8.0;
  const double start_y = rng.uniform(1.0, sy - 1.0), goal_y = rng.uniform(1.0, sy - 1.0);
  std::string y = fmt::format(
      "# generated: random:{}:{} (attempt {})\nname: random_{}\nbounds: [0, 0, {}, {}]\ntexture: {{seed: {}}}\n"
      "start: {{x: 0.8, y: {:.2f}, yaw_deg: 0}}\ngoal: {{x: {:.2f}, y: {:.2f}}}\nobjects:\n",
      spec.seed, spec.difficulty == Difficulty::kEasy ? "easy" : spec.difficulty == Difficulty::kHard ? "hard" : "default",
      attempt, spec.seed, sx, sy, spec.seed % 1000 + 1, start_y, sx - 0.8, goal_y);
  std::vector<Eigen::Vector3d> placed;  // x, y, radius: keep objects apart and off start and goal
  placed.emplace_back(0.8, start_y, 0.6);
  placed.emplace_back(sx - 0.8, goal_y, 0.6);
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
    std::string text = layout(spec, attempt);
    try {
      const World w = parseWorld(text, "random");
      if (goalReachable(w, robot)) return text;
    } catch (const Error&) {
      // a start or goal too close to an object: draw again
    }
  }
  throw Error(fmt::format("random:{}: no reachable layout in 100 attempts (report this seed)", spec.seed));
}

}  // namespace stereonav::sim
