#include "stereonav/mission/robot_mission.hpp"

#include <chrono>
#include <cmath>

namespace stereonav::mission {
namespace {

/// Records the truth (or, without one, the estimate) beside each cycle's estimate.
class TruthRecorder final : public behavior::MissionObserver {
 public:
  TruthRecorder(const TruthSource* truth, std::vector<TrackRow>* track,
                const std::function<void(double, const Pose3&)>& on_truth)
      : truth_(truth), track_(track), on_truth_(on_truth) {}
  void onCycle(const behavior::CycleRecord& c) override {
    const Pose3 truth = truth_ ? truth_->truePose() : c.estimated;
    if (track_) track_->push_back(TrackRow{c.time_s, truth, c.estimated, c.command, c.layer});
    if (on_truth_ && truth_) on_truth_(c.time_s, truth);
  }

 private:
  const TruthSource* truth_;
  std::vector<TrackRow>* track_;
  const std::function<void(double, const Pose3&)>& on_truth_;
};

}  // namespace

double MissionOutcome::spl() const {
  if (!success() || !shortest_m) return 0.0;
  return *shortest_m / std::max(*shortest_m, path_length_m);
}

MissionOutcome runMission(RobotIO& io, const Pose2& start, const std::optional<Eigen::Vector2d>& goal,
                          const behavior::MissionOptions& options, const MissionRun& run) {
  const auto wall0 = std::chrono::steady_clock::now();
  behavior::Mission mission(io, options, start, goal);
  MissionOutcome out;
  TruthRecorder truth(run.truth, run.keep_track ? &out.track : nullptr, run.on_truth);
  if (run.keep_track || run.on_truth) mission.addObserver(truth);
  for (behavior::MissionObserver* o : run.observers) mission.addObserver(*o);
  mission.setControl(run.control);
  out.result = mission.run();
  out.goal_m = mission.goal();
  const Pose3& e = out.result.final_estimate;
  out.has_truth = run.truth != nullptr;
  const Pose3 t = run.truth ? run.truth->truePose() : e;
  out.goal_error_m = std::hypot(t.x_m - out.goal_m.x(), t.y_m - out.goal_m.y());
  out.est_error_m = std::hypot(t.x_m - e.x_m, t.y_m - e.y_m);
  out.path_length_m = run.truth ? run.truth->distanceTravelled() : out.result.estimated_distance_m;
  if (run.truth) out.collision = run.truth->collision();
  if (run.keep_track) out.world_grid = std::make_shared<const mapping::WorldGrid>(mission.worldGrid());
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace stereonav::mission
