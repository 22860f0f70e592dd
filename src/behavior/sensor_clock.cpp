#include "stereonav/behavior/sensor_clock.hpp"

#include <cmath>

namespace stereonav::behavior {

SensorFrame SensorClock::repair(SensorFrame frame, double cycle_s) {
  if (!std::isfinite(frame.time_s)) return frame;  // the survive layer's to judge, not a new epoch
  const double t_s = frame.time_s + offset_s_;
  if (started_ && t_s < last_s_ - cycle_s) {
    offset_s_ += last_s_ + cycle_s - t_s;
    ++resets_;
  }
  frame.time_s += offset_s_;
  frame.encoders.time_s += offset_s_;
  if (frame.compass) frame.compass->time_s += offset_s_;
  if (frame.stereo) frame.stereo->time_s += offset_s_;
  last_s_ = frame.time_s;
  started_ = true;
  return frame;
}

}  // namespace stereonav::behavior
