#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"

namespace stereonav::positioning {
namespace {

OdometryGeometry geometry(int bits = 16) {
  OdometryGeometry g;
  g.wheel_base_m = 0.25;
  g.left_wheel_radius_m = g.right_wheel_radius_m = 0.05;
  g.ticks_per_rev = 1000;
  g.counter_bits = bits;
  return g;
}

/// Feeds per-step tick increments (dl, dr) n times, counters starting at `start` (to cross the wrap).
Pose3 run(DeadReckoning& dr, int dl, int dr_ticks, int n, std::uint32_t start, int bits) {
  const std::uint64_t mask = (bits == 32) ? 0xFFFFFFFFull : (1ull << bits) - 1;
  std::int64_t l = start, r = start;
  dr.update(EncoderReading{0, static_cast<std::uint32_t>(l & mask), static_cast<std::uint32_t>(r & mask)});
  for (int i = 1; i <= n; ++i) {
    l += dl;
    r += dr_ticks;
    dr.update(EncoderReading{0.01 * i, static_cast<std::uint32_t>(static_cast<std::uint64_t>(l) & mask),
                             static_cast<std::uint32_t>(static_cast<std::uint64_t>(r) & mask)});
  }
  return dr.pose();
}

TEST(DeadReckoning, StraightLineIsExactAcrossCounterWrap) {
  for (const int bits : {16, 32}) {
    DeadReckoning dr(geometry(bits), Pose2{1.0, 2.0, 0.0});
    const std::uint32_t near_wrap = bits == 16 ? 65000u : 4294967000u;
    const Pose3 p = run(dr, 10, 10, 1000, near_wrap, bits);  // 10000 ticks = 10 revolutions = pi m
    EXPECT_NEAR(p.x_m, 1.0 + std::numbers::pi, 1e-9) << bits;
    EXPECT_NEAR(p.y_m, 2.0, 1e-12) << bits;
    EXPECT_NEAR(dr.distance(), std::numbers::pi, 1e-9);
  }
  // Backwards across the wrap too.
  DeadReckoning back(geometry(16), Pose2{});
  EXPECT_NEAR(run(back, -7, -7, 100, 300, 16).x_m, -700 * 2 * std::numbers::pi * 0.05 / 1000, 1e-9);
}

TEST(DeadReckoning, TurnInPlaceAndCircleOfKnownRadius) {
  // In place: wheels opposite by s each -> dtheta = 2 s / B (eq. 4, counter-clockwise).
  DeadReckoning spin(geometry(), Pose2{});
  const double per_tick = 2 * std::numbers::pi * 0.05 / 1000;
  const Pose3 s = run(spin, -5, 5, 200, 0, 16);
  EXPECT_NEAR(s.yaw_rad, wrapAngle(2 * 1000 * per_tick / 0.25), 1e-9);
  EXPECT_NEAR(s.x_m, 0.0, 1e-12);
  // A circle: right wheel on radius R + B/2, left on R - B/2; a full lap returns to the start
  // (eq. 2 is first order: the error shrinks with the step).
  const double R = 1.0, B = 0.25;
  const int steps = 20000;
  const double lap_ticks_r = 2 * std::numbers::pi * (R + B / 2) / per_tick, lap_ticks_l = 2 * std::numbers::pi * (R - B / 2) / per_tick;
  DeadReckoning circle(geometry(32), Pose2{});
  std::int64_t l = 0, r = 0;
  circle.update(EncoderReading{0, 0, 0});
  double max_radius_error = 0;
  for (int i = 1; i <= steps; ++i) {
    l = std::llround(lap_ticks_l * i / steps);
    r = std::llround(lap_ticks_r * i / steps);
    circle.update(EncoderReading{0.01 * i, static_cast<std::uint32_t>(l), static_cast<std::uint32_t>(r)});
    const Pose3& p = circle.pose();
    max_radius_error = std::max(max_radius_error, std::abs(std::hypot(p.x_m, p.y_m - R) - R));
  }
  EXPECT_LT(max_radius_error, 2e-3);
  EXPECT_LT(std::hypot(circle.pose().x_m, circle.pose().y_m), 2e-3);
}

TEST(DeadReckoning, PitchShortensThePlanarStep) {
  DeadReckoning dr(geometry(), Pose2{});
  dr.update(EncoderReading{0, 0, 0});
  dr.update(EncoderReading{0.1, 1000, 1000}, degToRad(10));  // eq. 5
  const double u = 2 * std::numbers::pi * 0.05;
  EXPECT_NEAR(dr.pose().x_m, u * std::cos(degToRad(10)), 1e-12);
  EXPECT_NEAR(dr.pose().z_m, u * std::sin(degToRad(10)), 1e-12);
}

TEST(TickDelta, ShortestWayRoundTheCounter) {
  EXPECT_EQ(tickDelta(5, 65530, 16), 11);
  EXPECT_EQ(tickDelta(65530, 5, 16), -11);
  EXPECT_EQ(tickDelta(3, 4294967290u, 32), 9);
  EXPECT_EQ(tickDelta(100, 100, 16), 0);
}

}  // namespace
}  // namespace stereonav::positioning

#include "stereonav/core/error.hpp"
#include "stereonav/positioning/umbmark.hpp"

namespace stereonav::positioning {
namespace {

TEST(Umbmark, ErrorCentresGiveEdAndEb) {
  OdometryGeometry g;
  g.wheel_base_m = 0.26;
  // No error: the robot returns to the start.
  const UmbmarkResult none = computeUmbmark(3.0, g, {{0, 0}}, {{0, 0}});
  EXPECT_NEAR(none.ed, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(none.eb, 1.0);
  // Equal x errors in both directions: a turn error only (alpha), no diameter error.
  const UmbmarkResult turns = computeUmbmark(3.0, g, {{-0.12, 0.3}}, {{-0.12, -0.3}});
  EXPECT_NEAR(turns.ed, 1.0, 1e-9);
  EXPECT_NEAR(turns.eb, (std::numbers::pi / 2) / (std::numbers::pi / 2 - 0.24 / 12.0), 1e-12);
  EXPECT_NEAR(turns.corrected.wheel_base_m, 0.26 * turns.eb, 1e-12);
  // Opposite x errors: curved legs (beta), the mean radius kept.
  const UmbmarkResult legs = computeUmbmark(3.0, g, {{-0.1, 0}}, {{0.1, 0}});
  EXPECT_GT(legs.ed, 1.0);
  EXPECT_NEAR(legs.eb, 1.0, 1e-12);
  EXPECT_NEAR(legs.corrected.left_wheel_radius_m + legs.corrected.right_wheel_radius_m, 2 * g.left_wheel_radius_m, 1e-12);
  EXPECT_THROW(computeUmbmark(3.0, g, {}, {{0, 0}}), Error);
}

}  // namespace
}  // namespace stereonav::positioning
