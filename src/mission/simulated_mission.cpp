#include "stereonav/mission/simulated_mission.hpp"

#include <chrono>
#include <cmath>

#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/simulated_robot_io.hpp"

namespace stereonav::mission {
namespace {

/// Records the truth beside each cycle's estimate.
class TruthRecorder final : public behavior::MissionObserver {
 public:
  TruthRecorder(const sim::SimulatedRobotIO& io, std::vector<TrackRow>* track,
                const std::function<void(double, const Pose3&)>& on_truth)
      : io_(io), track_(track), on_truth_(on_truth) {}
  void onCycle(const behavior::CycleRecord& c) override {
    if (track_) track_->push_back(TrackRow{c.time_s, io_.robot().truePose(), c.estimated, c.command, c.layer});
    if (on_truth_) on_truth_(c.time_s, io_.robot().truePose());
  }

 private:
  const sim::SimulatedRobotIO& io_;
  std::vector<TrackRow>* track_;
  const std::function<void(double, const Pose3&)>& on_truth_;
};

}  // namespace

double MissionOutcome::spl() const {
  if (!success() || !shortest_m) return 0.0;
  return *shortest_m / std::max(*shortest_m, path_length_m);
}

MissionOutcome simulateMission(const sim::World& world, const std::optional<Eigen::Vector2d>& goal,
                               const behavior::MissionOptions& options, const SimulatedMissionOptions& run) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::World w = world;
  if (goal) w.goal = *goal;
  sim::SimulationOptions so;
  so.seed = run.seed;
  sim::SimulatedRobotIO io(w, so);
  behavior::Mission mission(io, options, w.start, goal);
  MissionOutcome out;
  if (goal) out.shortest_m = sim::shortestPathLength(w, so.robot);
  TruthRecorder truth(io, run.keep_track ? &out.track : nullptr, run.on_truth);
  if (run.keep_track || run.on_truth) mission.addObserver(truth);
  for (behavior::MissionObserver* o : run.observers) mission.addObserver(*o);
  mission.setControl(run.control);
  out.result = mission.run();
  out.goal_m = mission.goal();
  const Pose3& t = io.robot().truePose();
  out.goal_error_m = std::hypot(t.x_m - out.goal_m.x(), t.y_m - out.goal_m.y());
  out.est_error_m = std::hypot(t.x_m - out.result.final_estimate.x_m, t.y_m - out.result.final_estimate.y_m);
  out.path_length_m = io.robot().distanceTravelled();
  out.collision = io.robot().collision();
  if (run.keep_track) out.world_grid = std::make_shared<const mapping::WorldGrid>(mission.worldGrid());
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace stereonav::mission
