#pragma once
// §II.B: the compass heading, calibrated. Hard iron (a field offset fixed to the robot) and soft iron
// (a distortion of it) turn the horizontal field's circle into an offset ellipse; an ellipse fitted
// to a turn-in-place recording undoes both, as drone autopilots do. Declination and the compass's
// mounting offset are subtracted from the heading.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "stereonav/core/sensors.hpp"

namespace stereonav::positioning {

struct CompassCalibration {
  Eigen::Vector2d hard_iron = Eigen::Vector2d::Zero();    ///< offset of the horizontal field [earth field units]
  Eigen::Matrix2d soft_iron = Eigen::Matrix2d::Identity();  ///< maps the ellipse back to a circle
  double field_scale = 1.0;            ///< the fitted circle's radius: the local horizontal field
  double declination_rad = 0.0;        ///< magnetic north east of true north
  double mounting_offset_rad = 0.0;    ///< the compass's yaw on the robot

  /// The reading with its field corrected and its heading recomputed (tilt-compensated).
  CompassReading apply(const CompassReading& raw) const;
};

/// Fits the calibration to readings taken while the robot turns in place (at least a full turn, level).
/// nullopt when the samples do not span enough of the circle or the fit is degenerate.
std::optional<CompassCalibration> fitCompassCalibration(const std::vector<CompassReading>& turn, double declination_rad = 0.0);

}  // namespace stereonav::positioning
