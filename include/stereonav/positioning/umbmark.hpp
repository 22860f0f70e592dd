#pragma once
// Odometry calibration by UMBmark (Borenstein & Feng 1996): the robot drives a square of side L by
// its own odometry, clockwise and counter-clockwise, several times; the return position errors give
// Eb (wheel base error) and Ed (right/left wheel diameter ratio), and from them the corrected wheel
// radii and wheel base of eq. 1-4.
#include <vector>

#include <Eigen/Core>

#include "stereonav/positioning/dead_reckoning.hpp"

namespace stereonav::positioning {

struct UmbmarkResult {
  double ed = 1.0;  ///< actual right / left wheel diameter
  double eb = 1.0;  ///< actual / nominal wheel base
  OdometryGeometry corrected;
};

/// `cw_errors`, `ccw_errors`: where the robot stopped minus where it started, in the start frame
/// (x along the first leg, y to its left) [m]. Throws Error with fewer than one run per direction.
UmbmarkResult computeUmbmark(double side_m, const OdometryGeometry& nominal, const std::vector<Eigen::Vector2d>& cw_errors,
                             const std::vector<Eigen::Vector2d>& ccw_errors);

}  // namespace stereonav::positioning
