#include "stereonav/mission/simulated_mission.hpp"

#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/simulated_robot_io.hpp"

namespace stereonav::mission {
namespace {

class SimulatorTruth final : public TruthSource {
 public:
  explicit SimulatorTruth(const sim::SimulatedRobotIO& io) : io_(io) {}
  Pose3 truePose() const override { return io_.robot().truePose(); }
  double distanceTravelled() const override { return io_.robot().distanceTravelled(); }
  std::optional<sim::Collision> collision() const override { return io_.robot().collision(); }

 private:
  const sim::SimulatedRobotIO& io_;
};

}  // namespace

MissionOutcome simulateMission(const sim::World& world, const std::optional<Eigen::Vector2d>& goal,
                               const behavior::MissionOptions& options, const SimulatedMissionOptions& run) {
  sim::World w = world;
  if (goal) w.goal = *goal;
  sim::SimulationOptions so;
  so.seed = run.seed;
  sim::SimulatedRobotIO simulator(w, so);
  const SimulatorTruth truth(simulator);
  std::unique_ptr<robot::FaultyRobotIO> faulty;
  if (!run.faults.empty()) {
    faulty = std::make_unique<robot::FaultyRobotIO>(simulator, run.faults, run.seed, so.robot.wheel_base_m,
                                                    so.robot.encoder_counter_bits);
  }
  RobotIO& sensed = faulty ? static_cast<RobotIO&>(*faulty) : simulator;
  std::unique_ptr<RobotIO> wrapped;
  if (run.wrap_io) wrapped = run.wrap_io(sensed);
  RobotIO& io = wrapped ? *wrapped : sensed;
  MissionOutcome out = runMission(io, w.start, goal, options,
                                  MissionRun{.keep_track = run.keep_track, .observers = run.observers, .control = run.control,
                                             .truth = &truth, .on_truth = run.on_truth});
  if (goal) out.shortest_m = sim::shortestPathLength(w, so.robot);
  if (faulty) out.faults_injected = faulty->counts().total();
  out.people = simulator.peopleEvents();
  return out;
}

}  // namespace stereonav::mission
