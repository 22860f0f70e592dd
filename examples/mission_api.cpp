// The mission through the library: a simulated run of the built-in room with an observer that
// prints each plan, a second thread that stops it after `limit` seconds of wall time, and the
// reports written by the library. Build: cmake --build build --target mission_api_example;
// run: build/examples/mission_api_example [OUT_DIR [LIMIT_S]].
#include <chrono>
#include <cstdlib>
#include <thread>

#include <fmt/format.h>

#include "stereonav/mission/report.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/mission/simulated_mission.hpp"

using namespace stereonav;

namespace {

/// Prints each plan: the chosen arc of the 23, or that none is feasible.
struct PlanPrinter final : behavior::MissionObserver {
  void onPlan(const behavior::PlanRecord& p) override {
    fmt::print("t {:5.1f} s  at ({:.2f}, {:.2f})  arc {:>2} of {}\n", p.time_s, p.estimated.x_m, p.estimated.y_m,
               p.plan->chosen, p.planner->arcs().size());
  }
};

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "mission-api-example";
  const double limit_s = argc > 2 ? std::atof(argv[2]) : 60.0;
  const sim::World world = sim::loadWorld("room");
  behavior::MissionOptions options = mission::defaultMissionOptions();
  mission::applyRobotConfig(options, "", mission::kMissionEstimator, options.complex);  // "" = no robot.yaml

  PlanPrinter printer;
  mission::FrameWriter frames(out);
  behavior::MissionControl control;  // thread-safe: stop, emergencyStop, resume, setGoal, setGoalPixel
  std::jthread watchdog([&](std::stop_token done) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
    while (!done.stop_requested() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!done.stop_requested()) control.stop();
  });
  const mission::MissionOutcome m = mission::simulateMission(
      world, world.goal, options,
      {.seed = 1, .keep_track = true, .observers = {&printer, &frames}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  watchdog.request_stop();
  mission::writeRunReport(out, {&world, world.name, 1, options, "", m, frames.files()});
  fmt::print("{}: {}, {:.3f} m from the goal; reports in {}/\n", behavior::toString(m.result.status), m.result.reason,
             m.goal_error_m, out);
  return 0;
}
