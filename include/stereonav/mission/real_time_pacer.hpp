#pragma once
// Paces a simulated mission to the wall clock (a person watching, a viewer driving it): each cycle
// waits until its robot time, divided by `speed`, has passed since the first. The mission measures
// its own cycle time before observers run, so the waiting is not counted as the stack's.
#include <chrono>
#include <thread>

#include "stereonav/behavior/mission_observer.hpp"

namespace stereonav::mission {

class RealTimePacer final : public behavior::MissionObserver {
 public:
  explicit RealTimePacer(double speed = 1.0) : speed_(speed > 0 ? speed : 1.0) {}
  void onCycle(const behavior::CycleRecord& c) override {
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
      started_ = true;
      wall0_ = now;
      robot0_s_ = c.time_s;
      return;
    }
    const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>((c.time_s - robot0_s_) / speed_));
    if (due > now) std::this_thread::sleep_until(due);
  }

 private:
  double speed_;
  bool started_ = false;
  std::chrono::steady_clock::time_point wall0_;
  double robot0_s_ = 0;
};

}  // namespace stereonav::mission
