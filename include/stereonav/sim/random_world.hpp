#pragma once
// Procedural worlds for benchmarks: "random:SEED[:easy|default|hard|trap|crowd]". Obstacle density, ramps,
// overhangs (tables) and ferrous objects grow with the difficulty; the goal is always reachable for
// the default robot's footprint (checked on the true traversability grid; layouts that fail are
// redrawn, deterministically).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace stereonav::sim {

/// How a random world, and a range of them, is written (for help texts and errors).
inline constexpr const char* kRandomWorldSyntax = "random:SEED[:easy|default|hard|trap|crowd]";
inline constexpr const char* kRandomWorldsSyntax = "random:FIRST..LAST[:easy|default|hard|trap|crowd]";

/// kTrap: a U-shaped pen or a dead-end corridor across the line from start to goal, its mouth to the
/// start, and for half the seeds a wall with one doorway off that line (issue 19's trap worlds).
/// kCrowd: the default clutter and two to four people walking across the room or round a loop,
/// 0.5-1.2 m/s, their ways clear of the furniture (issue 19's moving obstacles).
enum class Difficulty { kEasy, kDefault, kHard, kTrap, kCrowd };

struct RandomWorldSpec {
  std::uint64_t seed = 1;
  Difficulty difficulty = Difficulty::kDefault;
};

/// Parses "random:SEED[:difficulty]"; nullopt when the text does not start with "random:".
/// Throws Error on a malformed seed or difficulty.
std::optional<RandomWorldSpec> parseRandomWorldSpec(std::string_view text);

/// The world file (YAML) of a random world: inspectable, and loadable like any other.
std::string randomWorldYaml(const RandomWorldSpec& spec);

}  // namespace stereonav::sim
