#pragma once
// Ground truth the simulator knows and the stack must estimate: the true traversability of the world
// for a robot's footprint, on a grid of any resolution (world frame, cell (i, j) covers
// [x_min + i c, x_min + (i + 1) c) x [y_min + j c, y_min + (j + 1) c)).
#include <cstdint>
#include <optional>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {

enum class TrueCell : std::uint8_t {
  kFree = 0,      ///< the body fits above the ground here (under a high table, on a ramp or a low sill too)
  kObstacle = 1,  ///< something between the ground clearance and the body's top, or a step too high
};

struct TraversabilityGrid {
  double cell_m = 0.1;
  double x_min_m = 0, y_min_m = 0;
  Image<std::uint8_t> cells;   ///< TrueCell per cell; column i = x, row j = y (north up = increasing j)
  ImageF32 ground_height;      ///< drivable surface height at the cell centre [m]
  TrueCell at(double x_m, double y_m) const;
  std::optional<std::pair<int, int>> index(double x_m, double y_m) const;
};

/// The true grid for a robot: a cell is an obstacle where any point of it (centre and corners) has an
/// obstacle within the body's height band, or where the ground steps by more than the clearance.
TraversabilityGrid trueTraversability(const World& world, const RobotGeometry& robot, double cell_m);

/// Whether what stands in the body's height band over `p` only hangs there: something whose underside
/// is above the ground clearance (a table top lower than the body), and nothing reaching down to the
/// ground. The floor under it is in view from afar while the top is not.
bool underLowTop(const World& world, const RobotGeometry& robot, const Eigen::Vector2d& p);

/// Whether the robot's footprint (a disc of its half diagonal) can travel from start to goal on the grid.
bool goalReachable(const World& world, const RobotGeometry& robot);

/// Length of the shortest collision-free path from start to goal on an 8-connected 5 cm grid (the
/// disc of the half diagonal), or nullopt when unreachable.
std::optional<double> shortestPathLength(const World& world, const RobotGeometry& robot);

}  // namespace stereonav::sim
