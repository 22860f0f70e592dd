#pragma once
// The local map's window (§III.C): square cells over the ground around the robot, in the LEVEL robot
// frame (docs/frames.md): origin on the ground under the wheel-axis centre, X forward along the
// heading but horizontal, Y left, Z up (gravity). Cell (i, j) covers
// [x_min + i c, x_min + (i + 1) c) x [y_min + j c, y_min + (j + 1) c); i counts forward, j to the left.
#include <optional>

#include <Eigen/Core>

namespace stereonav::mapping {

struct GridGeometry {
  double cell_m = 0.1;
  double x_min_m = -0.3;  ///< the window starts behind the wheel axis, so the body is on the map
  double y_min_m = -1.5;
  int cols = 33;  ///< along X (forward)
  int rows = 30;  ///< along Y (left)

  int size() const { return cols * rows; }
  int index(int i, int j) const { return j * cols + i; }
  int col(int index) const { return index % cols; }
  int row(int index) const { return index / cols; }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < cols && j < rows; }
  /// The cell holding a point of the level frame, or nullopt outside the window.
  std::optional<int> cellAt(double x_m, double y_m) const;
  Eigen::Vector2d centre(int i, int j) const { return {x_min_m + (i + 0.5) * cell_m, y_min_m + (j + 0.5) * cell_m}; }
  Eigen::Vector2d centre(int index) const { return centre(col(index), row(index)); }
};

/// The paper's window: `range_m` ahead of the wheel axis (3 m), `behind_m` behind it, `half_width_m`
/// to each side, square cells of `cell_m` (10 cm).
struct WindowOptions {
  double cell_m = 0.1;
  double range_m = 3.0;
  double behind_m = 0.3;
  double half_width_m = 1.5;
  void validate() const;
  GridGeometry geometry() const;
};

}  // namespace stereonav::mapping
