#include "stereonav/positioning/umbmark.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::positioning {

UmbmarkResult computeUmbmark(double L, const OdometryGeometry& nominal, const std::vector<Eigen::Vector2d>& cw,
                             const std::vector<Eigen::Vector2d>& ccw) {
  if (cw.empty() || ccw.empty()) {
    throw Error(fmt::format("UMBmark needs runs in both directions (got {} clockwise, {} counter-clockwise)", cw.size(),
                            ccw.size()));
  }
  if (!(L > 0)) throw Error(fmt::format("UMBmark square side {} m: must be > 0", L));
  Eigen::Vector2d c_cw = Eigen::Vector2d::Zero(), c_ccw = Eigen::Vector2d::Zero();
  for (const auto& e : cw) c_cw += e / static_cast<double>(cw.size());
  for (const auto& e : ccw) c_ccw += e / static_cast<double>(ccw.size());
  // Borenstein & Feng: the centres of gravity of the return errors separate the two error types.
  // alpha (wheel base: the turns are off the same way in both directions) and beta (diameters: the
  // legs curve the same way, which shows with opposite signs). Signs for this project's frames
  // (x forward, y left, yaw counter-clockwise): checked against the simulator in tests.
  const double alpha = (c_cw.x() + c_ccw.x()) / (-4.0 * L);
  const double beta = (c_cw.x() - c_ccw.x()) / (-4.0 * L);
  UmbmarkResult r;
  const double b = nominal.wheel_base_m;
  const double R = std::abs(beta) > 1e-12 ? (L / 2.0) / std::sin(beta / 2.0) : 1e12;
  r.ed = (R + b / 2.0) / (R - b / 2.0);
  r.eb = (std::numbers::pi / 2.0) / (std::numbers::pi / 2.0 - alpha);
  r.corrected = nominal;
  // Relative to the radii the test was driven with (so that repeated tests compound), mean kept.
  r.corrected.left_wheel_radius_m = nominal.left_wheel_radius_m * 2.0 / (r.ed + 1.0);
  r.corrected.right_wheel_radius_m = nominal.right_wheel_radius_m * 2.0 * r.ed / (r.ed + 1.0);
  r.corrected.wheel_base_m = r.eb * b;
  return r;
}

}  // namespace stereonav::positioning
