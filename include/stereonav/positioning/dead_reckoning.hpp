#pragma once
// §II.A, eq. 2-4 (and the 3D form of eq. 5 with the pitch): the pose from encoder ticks.
// Counter wrap-around (16- or 32-bit) is undone before the ticks are used.
#include <cstdint>
#include <utility>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/sensors.hpp"

namespace stereonav::positioning {

/// The encoder geometry the estimator believes (calibrated wheel radii and wheel base).
struct OdometryGeometry {
  double wheel_base_m = 0.26;          ///< B
  double left_wheel_radius_m = 0.05;
  double right_wheel_radius_m = 0.05;
  int ticks_per_rev = 2048;
  int counter_bits = 16;
  void validate() const;
};

/// Signed tick difference between two readings of a counter that wraps at 2^bits (the shortest way round).
std::int64_t tickDelta(std::uint32_t now, std::uint32_t before, int bits);

/// The left and right wheels' travel between two readings [m] (eq. 2).
std::pair<double, double> wheelTravel(const OdometryGeometry& geometry, const EncoderReading& now,
                                      const EncoderReading& before);

class DeadReckoning {
 public:
  DeadReckoning(const OdometryGeometry& geometry, const Pose2& start);
  /// eq. 2-5 for the ticks since the last reading; climb_rad: the pitch-up angle (eq. 5's phi), 0 on the flat.
  void update(const EncoderReading& reading, double climb_rad = 0.0);
  const Pose3& pose() const { return pose_; }
  double distance() const { return distance_m_; }
  /// The last update's travel (eq. 3) [m] and encoder heading change (eq. 4) [rad].
  double lastTravel() const { return last_du_; }
  double lastTurn() const { return last_dtheta_; }
  /// Whether `reading` is a wheel's possible motion since the last one: neither wheel's speed changed
  /// by more than `max_accel_mps2` over the interval (plus 0.05 m/s). A counter glitch or a bit error
  /// is a jump no motor gives. True for the first reading and for one at the same time.
  bool plausible(const EncoderReading& reading, double max_accel_mps2) const;
  /// Takes `reading` as the counters' new origin, without moving (after a counter reset).
  void resync(const EncoderReading& reading);

 private:
  /// The wheels' travel [m] from `before` to `now`.
  double last_du_ = 0, last_dtheta_ = 0;
  double left_mps_ = 0, right_mps_ = 0;  ///< the wheels' speeds over the last interval
  OdometryGeometry geo_;
  Pose3 pose_;
  double distance_m_ = 0;
  bool has_last_ = false;
  EncoderReading last_;
};

}  // namespace stereonav::positioning
