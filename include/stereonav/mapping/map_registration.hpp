#pragma once
// Beyond the paper: where the remembered world grid puts the robot. A frame's obstacle cells (its own
// points, not inferred ones) are laid on the world grid at poses around the estimate, and the offset
// under which most of them land on remembered obstacles is a measurement of the estimate's position
// error: a correlative scan match (Olson, ICRA 2009) of the frame against the map. The compass and
// the camera bound the heading; nothing else bounds the position, whose error grows with the
// distance driven, so that on a long patrol the map is fused in a frame that drifts from the world's
// and remembers its walls twice (docs/soak.md). Matched against what the map held before, the robot
// keeps to the frame in which the map was built.
#include <string_view>

#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/mapping/world_grid.hpp"

namespace stereonav::mapping {

struct MapRegistrationOptions {
  bool enabled = true;
  double search_m = 0.3;             ///< offsets up to this in x and y ...
  double step_m = 0.05;              ///< ... in steps of this (half a cell), refined by a parabola
  double search_rad = 0.0349065850;  ///< and heading offsets up to 2 degrees ...
  double step_rad = 0.0174532925;    ///< ... in steps of 1 degree (searched, not applied)
  int min_cells = 15;                ///< the frame's obstacle cells, at least
  int max_cells = 200;               ///< at most this many of them, and of its floor cells, are compared (evenly picked)
  /// A world cell counts as a remembered obstacle in proportion to its log-odds up to this value
  /// (the evidence of about three frames); fresh and doubtful cells count less.
  float settled_log_odds = 2.5f;
  /// The frame's free floor cells count against an offset that lays them on remembered obstacles,
  /// with this weight per cell (0: obstacle cells alone).
  double floor_weight = 1.0;
  double min_matched_share = 0.5;    ///< at the best offset this share of the cells lands on the map
  double min_gain_share = 0.08;      ///< ... and this share more than at the estimate itself
  /// The offsets that score within this share of the cells of the best one say how well the match
  /// is pinned down (along a plain wall it is not): their spread is the fix's covariance.
  double near_best_share = 0.04;
  double min_sigma_m = 0.06;         ///< the fix's standard deviation, at least: what the fixes scatter by (docs/positioning.md)
  void validate() const;
};

struct MapRegistration {
  bool found = false;
  std::string_view why;                           ///< when not found: the reason (for reports)
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();  ///< world frame: add to the estimate's position
  double yaw_offset_rad = 0;                      ///< the heading offset of the best match (not a fix)
  Eigen::Matrix2d covariance_m2 = Eigen::Matrix2d::Identity();
  int cells = 0;                                  ///< the frame's obstacle cells compared
  /// The score at the estimate and at the best offset, in cells: the frame's obstacle cells on
  /// remembered obstacles, less floor_weight times its floor cells on them.
  double matched_at_estimate = 0, matched_at_best = 0;
};

/// Matches `frame` (one frame's classified cells, in the level frame of `robot`) against `grid` as it
/// was before the frame is fused. Deterministic; a few hundred microseconds at the defaults.
MapRegistration registerToMap(const WorldGrid& grid, const TerrainMap& frame, const Pose2& robot,
                              const MapRegistrationOptions& options);

}  // namespace stereonav::mapping
