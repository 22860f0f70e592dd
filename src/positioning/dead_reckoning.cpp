#include "stereonav/positioning/dead_reckoning.hpp"

#include <cmath>
#include <numbers>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::positioning {

void OdometryGeometry::validate() const {
  requireThat(wheel_base_m > 0.0, "odometry.wheel_base_m", wheel_base_m, "> 0");
  requireThat(left_wheel_radius_m > 0.0, "odometry.left_wheel_radius_m", left_wheel_radius_m, "> 0");
  requireThat(right_wheel_radius_m > 0.0, "odometry.right_wheel_radius_m", right_wheel_radius_m, "> 0");
  requireInRange("odometry.ticks_per_rev", ticks_per_rev, 1, 1 << 20);
  requireInRange("odometry.counter_bits", counter_bits, 8, 32);
}

std::int64_t tickDelta(std::uint32_t now, std::uint32_t before, int bits) {
  const std::uint64_t modulus = 1ull << bits;
  std::int64_t d = static_cast<std::int64_t>((static_cast<std::uint64_t>(now) - before) & (modulus - 1));
  if (d >= static_cast<std::int64_t>(modulus / 2)) d -= static_cast<std::int64_t>(modulus);
  return d;
}

DeadReckoning::DeadReckoning(const OdometryGeometry& geometry, const Pose2& start) : geo_(geometry) {
  geo_.validate();
  pose_.x_m = start.x_m;
  pose_.y_m = start.y_m;
  pose_.yaw_rad = start.yaw_rad;
}

std::pair<double, double> wheelTravel(const OdometryGeometry& g, const EncoderReading& now, const EncoderReading& before) {
  const double per_tick = 2.0 * std::numbers::pi / g.ticks_per_rev;
  return {static_cast<double>(tickDelta(now.left_ticks, before.left_ticks, g.counter_bits)) * per_tick * g.left_wheel_radius_m,
          static_cast<double>(tickDelta(now.right_ticks, before.right_ticks, g.counter_bits)) * per_tick * g.right_wheel_radius_m};
}

bool DeadReckoning::plausible(const EncoderReading& r, double max_accel_mps2) const {
  const double dt = r.time_s - last_.time_s;
  if (!has_last_ || !(dt > 1e-6)) return true;
  const auto [dL, dR] = wheelTravel(geo_, r, last_);
  const double allowed = max_accel_mps2 * dt + 0.05;
  return std::abs(dL / dt - left_mps_) <= allowed && std::abs(dR / dt - right_mps_) <= allowed;
}

void DeadReckoning::resync(const EncoderReading& r) {
  last_ = r;
  has_last_ = true;
  left_mps_ = right_mps_ = 0.0;
  last_du_ = last_dtheta_ = 0.0;
}

void DeadReckoning::update(const EncoderReading& r, double climb_rad) {
  if (!has_last_) {
    resync(r);
    return;
  }
  const auto [dL, dR] = wheelTravel(geo_, r, last_);
  const double dt = r.time_s - last_.time_s;
  if (dt > 1e-6) left_mps_ = dL / dt, right_mps_ = dR / dt;
  last_ = r;
  const double du = 0.5 * (dL + dR);                  // eq. 3
  const double dtheta = (dR - dL) / geo_.wheel_base_m;  // eq. 4, counter-clockwise yaw (the paper's is clockwise)
  const double heading = pose_.yaw_rad;                // eq. 2 uses the heading before the step
  pose_.x_m += du * std::cos(heading) * std::cos(climb_rad);  // eq. 5
  pose_.y_m += du * std::sin(heading) * std::cos(climb_rad);
  pose_.z_m += du * std::sin(climb_rad);
  pose_.yaw_rad = wrapAngle(pose_.yaw_rad + dtheta);
  distance_m_ += std::abs(du);
  last_du_ = du;
  last_dtheta_ = dtheta;
}

}  // namespace stereonav::positioning
