// The stack's monotonic clock over a robot clock that jumps back (sensor_clock.hpp).
#include <gtest/gtest.h>

#include "stereonav/behavior/sensor_clock.hpp"

namespace stereonav::behavior {
namespace {

SensorFrame frameAt(double t_s) {
  SensorFrame f;
  f.time_s = t_s;
  f.encoders.time_s = t_s - 0.01;
  f.compass = CompassReading{};
  f.compass->time_s = t_s - 0.02;
  return f;
}

TEST(SensorClock, AJumpBackOfMoreThanACycleStartsAnEpochOneCycleAfterTheLastFrame) {
  SensorClock clock;
  constexpr double kCycle = 0.05;
  EXPECT_DOUBLE_EQ(clock.repair(frameAt(10.0), kCycle).time_s, 10.0);
  EXPECT_DOUBLE_EQ(clock.repair(frameAt(10.05), kCycle).time_s, 10.05);
  // The board's clock restarts at 0.3 s: the stack's time goes on at 10.10 s, every stamp moved alike.
  const SensorFrame reset = clock.repair(frameAt(0.3), kCycle);
  EXPECT_NEAR(reset.time_s, 10.10, 1e-12);
  EXPECT_NEAR(reset.encoders.time_s, 10.09, 1e-12);
  EXPECT_NEAR(reset.compass->time_s, 10.08, 1e-12);
  EXPECT_EQ(clock.resets(), 1);
  // The new epoch keeps its pace.
  EXPECT_NEAR(clock.repair(frameAt(0.35), kCycle).time_s, 10.15, 1e-12);
  EXPECT_NEAR(clock.offset_s(), 9.8, 1e-12);
}

TEST(SensorClock, AStepBackWithinACycleOrAStandingClockIsNotAReset) {
  SensorClock clock;
  constexpr double kCycle = 0.05;
  clock.repair(frameAt(5.0), kCycle);
  EXPECT_DOUBLE_EQ(clock.repair(frameAt(4.97), kCycle).time_s, 4.97);  // jitter: the estimators refuse what is old
  EXPECT_DOUBLE_EQ(clock.repair(frameAt(4.97), kCycle).time_s, 4.97);  // a silent board repeats its stamp
  EXPECT_DOUBLE_EQ(clock.repair(frameAt(60.0), kCycle).time_s, 60.0);  // forward is the survive layer's to judge
  EXPECT_EQ(clock.resets(), 0);
}

}  // namespace
}  // namespace stereonav::behavior
