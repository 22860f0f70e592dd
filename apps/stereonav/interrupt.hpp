#pragma once
// Ctrl-C (SIGINT) or SIGTERM while a mission runs stops the robot through its mission control, so
// that the reports are still written; a second one ends the program at once.
#include "stereonav/behavior/mission_control.hpp"
#include "stereonav/behavior/mission_observer.hpp"

namespace stereonav::app {

class InterruptStop final : public behavior::MissionObserver {
 public:
  /// Catches SIGINT and SIGTERM until destroyed.
  explicit InterruptStop(behavior::MissionControl& control);
  ~InterruptStop() override;
  InterruptStop(const InterruptStop&) = delete;
  InterruptStop& operator=(const InterruptStop&) = delete;

  void onCycle(const behavior::CycleRecord&) override;
  /// A signal came (e.g. to end `view` after its mission).
  static bool interrupted();

 private:
  behavior::MissionControl& control_;
};

}  // namespace stereonav::app
