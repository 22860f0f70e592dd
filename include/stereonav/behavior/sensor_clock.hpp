#pragma once
// The stack's clock, kept monotonic over a robot clock that jumps back (a board that reboots, a
// clock set back): a frame stamped more than a control cycle before the previous one starts a new
// epoch. Every later stamp (the frame's, its encoders', compass's and pair's: they share the board's
// clock, docs/protocol.md) is moved by the same offset, so that the new epoch continues one cycle
// after the last good frame. A smaller step back is left as it is: the estimators refuse the readings
// it makes older than the last ones (jitter, not a reset).
#include "stereonav/core/robot_io.hpp"

namespace stereonav::behavior {

class SensorClock {
 public:
  /// `frame` with its stamps moved into the stack's monotonic time; `cycle_s` is the time the frame
  /// was asked to advance by.
  SensorFrame repair(SensorFrame frame, double cycle_s);
  /// How many jumps back were taken as resets.
  int resets() const { return resets_; }
  /// The seconds added to the robot's stamps now.
  double offset_s() const { return offset_s_; }

 private:
  double offset_s_ = 0;
  double last_s_ = 0;
  bool started_ = false;
  int resets_ = 0;
};

}  // namespace stereonav::behavior
