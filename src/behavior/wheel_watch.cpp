#include "stereonav/behavior/wheel_watch.hpp"

#include <algorithm>
#include <cmath>

#include "stereonav/core/validate.hpp"

namespace stereonav::behavior {

void WheelWatchOptions::validate() const {
  requireThat(wheel_accel_mps2 > 0, "wheel_watch.wheel_accel_mps2", wheel_accel_mps2, "> 0");
  requireThat(min_commanded_mps > 0, "wheel_watch.min_commanded_mps", min_commanded_mps, "> 0");
  requireThat(stalled_share > 0 && stalled_share < 1, "wheel_watch.stalled_share", stalled_share, "in (0, 1)");
  requireThat(confirm_intervals >= 1 && confirm_intervals <= 100, "wheel_watch.confirm_intervals", confirm_intervals,
              "in [1, 100]");
  requireThat(tolerated_latency_s >= 0 && tolerated_latency_s <= 5, "wheel_watch.tolerated_latency_s", tolerated_latency_s,
              "in [0, 5] s");
  requireThat(hold_s >= 0 && hold_s <= 60, "wheel_watch.hold_s", hold_s, "in [0, 60] s");
  requireThat(give_up_stalls >= 1 && give_up_stalls <= 1000, "wheel_watch.give_up_stalls", give_up_stalls, "in [1, 1000]");
  requireThat(give_up_window_s > 0, "wheel_watch.give_up_window_s", give_up_window_s, "> 0 s");
}

void WheelWatch::update(const EncoderReading& reading, const MotorCommand& applied) {
  if (have_last_ && !(reading.time_s > last_.time_s)) return;
  if (!have_last_) {
    last_ = reading;
    have_last_ = true;
    return;
  }
  const double dt_s = reading.time_s - last_.time_s;
  const auto [left_m, right_m] = positioning::wheelTravel(geometry_, reading, last_);
  const double left_mps = left_m / dt_s, right_mps = right_m / dt_s;
  last_ = reading;
  // eq. 1: the wheels' commanded speeds; of those of the last tolerated_latency_s the weakest (0 where
  // they differ in sign), as far as each wheel can reach it from its last measured speed.
  const double half_turn_mps = applied.omega_radps * geometry_.wheel_base_m / 2, dv = o_.wheel_accel_mps2 * dt_s;
  commanded_.push_back({reading.time_s, applied.v_mps - half_turn_mps, applied.v_mps + half_turn_mps});
  while (commanded_.size() > 1 && commanded_.front().time_s < reading.time_s - o_.tolerated_latency_s - 1e-9) {
    commanded_.pop_front();
  }
  const auto weakest = [&](double Commanded::*wheel) {
    double lo = commanded_.front().*wheel, hi = lo;
    for (const Commanded& c : commanded_) lo = std::min(lo, c.*wheel), hi = std::max(hi, c.*wheel);
    return lo > 0 ? lo : hi < 0 ? hi : 0.0;
  };
  const auto stalled = [&](double commanded_mps, double before_mps, double measured_mps) {
    const double reachable_mps = std::clamp(commanded_mps, before_mps - dv, before_mps + dv);
    return std::abs(reachable_mps) >= o_.min_commanded_mps &&
           measured_mps * std::copysign(1.0, reachable_mps) < o_.stalled_share * std::abs(reachable_mps);
  };
  const bool mismatch = stalled(weakest(&Commanded::left_mps), left_mps_, left_mps) ||
                        stalled(weakest(&Commanded::right_mps), right_mps_, right_mps);
  left_mps_ = left_mps, right_mps_ = right_mps;
  mismatched_ = mismatch ? mismatched_ + 1 : 0;
  if (mismatched_ >= o_.confirm_intervals) {
    ++stalls_;
    mismatched_ = 0;
    hold_until_s_ = reading.time_s + o_.hold_s;
    stall_times_s_.push_back(reading.time_s);
    if (static_cast<int>(stall_times_s_.size()) > o_.give_up_stalls) stall_times_s_.pop_front();
  }
}

bool WheelWatch::givenUp(double time_s) const {
  return static_cast<int>(stall_times_s_.size()) >= o_.give_up_stalls &&
         time_s - stall_times_s_.front() <= o_.give_up_window_s;
}

}  // namespace stereonav::behavior
