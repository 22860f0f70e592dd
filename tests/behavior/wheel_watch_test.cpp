// A stalled wheel seen by its encoder against its command (wheel_watch.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "stereonav/behavior/wheel_watch.hpp"

namespace stereonav::behavior {
namespace {

/// Wheels driven at the motors' acceleration towards the command; `left_turns` false: the left wheel stands.
class Wheels {
 public:
  explicit Wheels(WheelWatch& watch) : watch_(watch) {}
  void drive(const MotorCommand& c, double seconds, bool left_turns = true) {
    const positioning::OdometryGeometry g;
    constexpr double kDt = 0.1, kAccel = 1.5;
    const double want_l = c.v_mps - c.omega_radps * g.wheel_base_m / 2, want_r = c.v_mps + c.omega_radps * g.wheel_base_m / 2;
    for (double t = 0; t < seconds - 1e-9; t += kDt) {
      const auto step = [&](double v, double want) { return v + std::clamp(want - v, -kAccel * kDt, kAccel * kDt); };
      left_mps_ = left_turns ? step(left_mps_, want_l) : 0.0;
      right_mps_ = step(right_mps_, want_r);
      const double per_m = g.ticks_per_rev / (2 * std::numbers::pi * g.left_wheel_radius_m);
      left_m_ += left_mps_ * kDt, right_m_ += right_mps_ * kDt, time_s_ += kDt;
      const auto ticks = [&](double m) { return static_cast<std::uint32_t>(std::llround(m * per_m)) & 0xffffu; };
      watch_.update(EncoderReading{time_s_, ticks(left_m_ + 100), ticks(right_m_ + 100)}, c);
    }
  }
  double time_s() const { return time_s_; }
  /// The last reading again, as a silent board repeats it.
  void repeat(const MotorCommand& c, int times) {
    for (int i = 0; i < times; ++i) watch_.update(EncoderReading{time_s_, 0, 0}, c);
  }

 private:
  WheelWatch& watch_;
  double left_mps_ = 0, right_mps_ = 0, left_m_ = 0, right_m_ = 0, time_s_ = 0;
};

TEST(WheelWatch, WheelsThatFollowTheirCommandsAreNeverStalled) {
  WheelWatch watch(WheelWatchOptions{}, positioning::OdometryGeometry{});
  Wheels wheels(watch);
  wheels.drive({.v_mps = 0.3}, 3);                      // from standing, at the motors' acceleration
  wheels.drive({.v_mps = 0.0, .omega_radps = 1.2}, 2);  // a turn in place: the left wheel backwards
  wheels.drive({.v_mps = 0.0, .omega_radps = -1.2}, 2);
  wheels.drive({.v_mps = -0.2}, 2);
  wheels.drive({.v_mps = 0.3}, 2);  // a reversal at once: the wheels need 0.3 s to reach it
  EXPECT_EQ(watch.stalls(), 0);
  EXPECT_FALSE(watch.holding(wheels.time_s()));
}

TEST(WheelWatch, AWheelThatStandsWhileCommandedIsAStallAfterThreeIntervalsAndTheRobotHolds) {
  WheelWatch watch(WheelWatchOptions{}, positioning::OdometryGeometry{});
  Wheels wheels(watch);
  wheels.drive({.v_mps = 0.3}, 2);
  wheels.drive({.v_mps = 0.3}, 0.2, false);
  EXPECT_EQ(watch.stalls(), 0);  // two intervals: not yet
  wheels.drive({.v_mps = 0.3}, 0.1, false);
  EXPECT_EQ(watch.stalls(), 1);
  EXPECT_TRUE(watch.holding(wheels.time_s() + 0.9));
  EXPECT_FALSE(watch.holding(wheels.time_s() + 1.1));
  EXPECT_FALSE(watch.givenUp(wheels.time_s()));
}

TEST(WheelWatch, RepeatedReadingsAreNotAStallAndFiveStallsInHalfAMinuteAreGivingUp) {
  WheelWatch watch(WheelWatchOptions{}, positioning::OdometryGeometry{});
  Wheels wheels(watch);
  wheels.drive({.v_mps = 0.3}, 2);
  wheels.repeat({.v_mps = 0.3}, 10);  // a dropout: the same reading, no motion measured, no stall
  EXPECT_EQ(watch.stalls(), 0);
  wheels.drive({}, 1.0);  // the robot stands; then five tries from standing
  for (int i = 0; i < 5; ++i) {
    EXPECT_FALSE(watch.givenUp(wheels.time_s()));
    // Each try stalls: a wheel that never starts is seen after the tolerated latency (0.3 s) and
    // three intervals.
    wheels.drive({.v_mps = 0.3}, 0.6, false);
    wheels.drive({}, 1.0);                     // and the robot stands
  }
  EXPECT_EQ(watch.stalls(), 5);
  EXPECT_TRUE(watch.givenUp(wheels.time_s()));
  EXPECT_FALSE(watch.givenUp(wheels.time_s() + 31));
}

TEST(WheelWatch, WheelsThatObeyTheirCommandsLateAreNotStalledUpToTheToleratedLatency) {
  // The motors follow each command `late` cycles after it was sent (a slow link).
  const auto stallsWith = [](int late) {
    WheelWatch watch(WheelWatchOptions{}, positioning::OdometryGeometry{});
    const positioning::OdometryGeometry g;
    const double per_m = g.ticks_per_rev / (2 * std::numbers::pi * g.left_wheel_radius_m);
    std::vector<MotorCommand> sent;
    double v = 0, travel_m = 0, t = 0;
    for (int k = 0; k < 120; ++k) {
      sent.push_back(MotorCommand{.v_mps = (k / 30) % 2 == 0 ? 0.3 : 0.0});  // go 3 s, stand 3 s
      const MotorCommand arrived = k >= late ? sent[static_cast<std::size_t>(k - late)] : MotorCommand{};
      v += std::clamp(arrived.v_mps - v, -0.15, 0.15);
      travel_m += v * 0.1, t += 0.1;
      const auto ticks = static_cast<std::uint32_t>(std::llround(travel_m * per_m)) & 0xffffu;
      watch.update(EncoderReading{t, ticks, ticks}, sent.back());
    }
    return watch.stalls();
  };
  EXPECT_EQ(stallsWith(0), 0);
  EXPECT_EQ(stallsWith(3), 0);  // 0.3 s late: tolerated
  EXPECT_GT(stallsWith(8), 0);  // 0.8 s late: the watch cannot tell it from a stall
}

}  // namespace
}  // namespace stereonav::behavior
