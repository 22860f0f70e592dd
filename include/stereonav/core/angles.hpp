#pragma once
// The one angle wrap of the project (DESIGN.md): every difference of headings goes through it,
// because +-180 degrees is the classic bug of compass fusion.
#include <cmath>
#include <numbers>

namespace stereonav {

/// Wraps an angle to [-pi, pi).
inline double wrapAngle(double angle_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (a < 0.0) a += two_pi;
  return a - std::numbers::pi;
}

/// The signed smallest rotation from `from_rad` to `to_rad`, in [-pi, pi).
inline double angleDifference(double to_rad, double from_rad) { return wrapAngle(to_rad - from_rad); }

constexpr double degToRad(double deg) { return deg * std::numbers::pi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace stereonav
