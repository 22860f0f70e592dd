#pragma once
// A stalled wheel, seen by comparing each wheel's commanded speed (eq. 1: v -/+ omega B/2), as far
// as the motors' acceleration lets the wheel reach it from its last measured speed, with the speed
// its encoder measured over the same interval. A wheel that is told to turn and does not (a
// jammed gear, a motor's lost power, a wheel caught on a cable) makes the robot swing round it; the
// encoders see it at once, long before the next plan would.
#include <deque>

#include "stereonav/core/robot_io.hpp"
#include "stereonav/core/sensors.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"

namespace stereonav::behavior {

struct WheelWatchOptions {
  /// The motors' acceleration, as the board limits it [m/s^2].
  double wheel_accel_mps2 = 1.5;
  /// A wheel commanded, and able to reach, at least this speed [m/s] ...
  double min_commanded_mps = 0.08;
  /// ... that turns, in the commanded direction, at less than this share of it ...
  double stalled_share = 0.25;
  /// ... in this many encoder intervals in a row is stalled (0.3 s at 0.1 s a cycle).
  int confirm_intervals = 3;
  /// A command may reach the motors this late (a board's queue, a slow link): each wheel is held to
  /// the weakest of the commands applied over this last stretch (none, where they differ in sign),
  /// so a robot that obeys late does not look stalled. A wheel that stops while the commands stay
  /// the same is seen as soon as before; one that never starts, this much later.
  double tolerated_latency_s = 0.3;
  /// After a stall the robot stands this long before it tries again, with a new plan.
  double hold_s = 1.0;
  /// This many stalls within `give_up_window_s` is a wheel that does not turn at all: the mission
  /// ends (sensor_fault) instead of trying again until its time limit.
  int give_up_stalls = 5;
  double give_up_window_s = 30.0;
  void validate() const;
};

class WheelWatch {
 public:
  WheelWatch(const WheelWatchOptions& options, const positioning::OdometryGeometry& geometry)
      : o_(options), geometry_(geometry) {}
  /// A fresh encoder reading and the command applied since the previous one; a repeated reading
  /// (the same time) is skipped, so a dropout does not look like a stall.
  void update(const EncoderReading& reading, const MotorCommand& applied);
  /// Whether the robot is to stand for a stall: from its detection until hold_s later.
  bool holding(double time_s) const { return stalls_ > 0 && time_s < hold_until_s_; }
  /// Stalls detected so far.
  int stalls() const { return stalls_; }
  /// Whether give_up_stalls stalls came within give_up_window_s up to `time_s`.
  bool givenUp(double time_s) const;

 private:
  WheelWatchOptions o_;
  positioning::OdometryGeometry geometry_;
  bool have_last_ = false;
  EncoderReading last_;
  double left_mps_ = 0, right_mps_ = 0;  ///< measured over the last interval
  int mismatched_ = 0;
  int stalls_ = 0;
  double hold_until_s_ = 0;
  std::deque<double> stall_times_s_;  ///< the latest give_up_stalls stalls
  struct Commanded {
    double time_s, left_mps, right_mps;
  };
  std::deque<Commanded> commanded_;  ///< the wheels' commanded speeds over tolerated_latency_s
};

}  // namespace stereonav::behavior
