#pragma once
// RobotIO (DESIGN.md): the one seam between the navigation stack and the world. The simulator, a real
// robot's drivers and a log player implement it, so the stack cannot tell them apart.
#include <optional>

#include "stereonav/core/image.hpp"
#include "stereonav/core/sensors.hpp"
#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav {

/// A rectified stereo pair from the head, with the geometry of eq. 10-11.
struct StereoFrame {
  double time_s = 0;
  ImageU8 left, right;
  RectifiedGeometry geometry;
};

/// Everything the robot senses in one cycle.
struct SensorFrame {
  double time_s = 0;
  EncoderReading encoders;
  std::optional<CompassReading> compass;  ///< absent in cycles without a compass sample
  double pan_rad = 0, tilt_rad = 0;       ///< the head's measured angles
  bool bumper = false;                    ///< the body's contact switch: a collision is felt
  std::optional<StereoFrame> stereo;      ///< when a pair was asked for and taken this cycle
};

/// What the stack commands: body speeds (eq. 1) and where the head should look.
struct MotorCommand {
  double v_mps = 0;        ///< forward speed of the wheel-axis centre
  double omega_radps = 0;  ///< yaw rate, counter-clockwise
  double pan_target_rad = 0, tilt_target_rad = 0;
};

class RobotIO {
 public:
  virtual ~RobotIO() = default;
  /// Applies a command until the next cycle.
  virtual void command(const MotorCommand& command) = 0;
  /// Lets `dt_s` of time pass (a real robot waits; the simulator steps) and returns what was sensed;
  /// with `want_stereo` it includes a stereo pair.
  virtual SensorFrame advance(double dt_s, bool want_stereo) = 0;
};

}  // namespace stereonav
