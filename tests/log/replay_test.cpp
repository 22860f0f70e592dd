#include <unistd.h>

#include <gtest/gtest.h>

#include "stereonav/log/recorder.hpp"
#include "stereonav/log/replay.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/mission/simulated_mission.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::log {
namespace {

/// Every cycle's estimate, for comparing a replay with its recording.
struct Estimates final : behavior::MissionObserver {
  std::vector<TimedPose> poses;
  void onCycle(const behavior::CycleRecord& c) override { poses.push_back(TimedPose{c.time_s, c.estimated}); }
};

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One log per process: CTest runs this suite's tests as separate processes, side by side.
    path_ = std::filesystem::temp_directory_path() / ("stereonav_replay_test_" + std::to_string(::getpid()) + ".mcap");
    const sim::World world = sim::loadWorld("room");
    options_ = mission::defaultMissionOptions();
    options_.survive.time_limit_s = 20;  // the calibration turn and a few metres of driving
    Recorder recorder(path_, {{"robot", "sim"}});
    recorded_ = new mission::MissionOutcome(mission::simulateMission(
        world, world.goal, options_,
        {.seed = 3, .keep_track = true, .observers = {&recorder}, .control = nullptr,
         .on_truth = [&recorder](double t, const Pose3& p) { recorder.truth(t, p); },
         .wrap_io = [&recorder](RobotIO& sim) { return recorder.wrap(sim); }, .faults = {}}));
    recorder.close({{"status", "stopped"}});
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(path_);
    delete recorded_;
  }

  /// Replays the log with `options`; returns the comparison and fills `estimates`.
  static ReplayComparison replay(const behavior::MissionOptions& options, Estimates& estimates) {
    const LogPlayer player(path_);
    const sim::World world = sim::loadWorld("room");
    behavior::MissionControl control(false);
    ReplayRobotIO io(player, control, /*skip_first_goal=*/true);
    mission::runMission(io, world.start, world.goal, options,
                        mission::MissionRun{.keep_track = false, .observers = {&estimates}, .control = &control,
                                            .truth = nullptr, .on_truth = {}});
    return io.comparison();
  }

  static inline std::filesystem::path path_;
  static inline behavior::MissionOptions options_;
  static inline mission::MissionOutcome* recorded_ = nullptr;
};

TEST_F(Replay, ARecordedMissionReplaysWithBitIdenticalCommandsAndPoses) {
  const LogPlayer player(path_);
  ASSERT_GT(player.steps().size(), 100u);
  ASSERT_FALSE(player.truth().empty());
  Estimates estimates;
  const ReplayComparison c = replay(options_, estimates);
  EXPECT_EQ(c.commands, static_cast<long long>(player.commands().size()));
  EXPECT_EQ(c.commands_differing, 0) << c.first_difference;
  EXPECT_EQ(c.requests_differing, 0);
  EXPECT_FALSE(c.ran_past_end);
  ASSERT_EQ(estimates.poses.size(), player.estimates().size());
  ASSERT_EQ(estimates.poses.size(), recorded_->track.size());
  for (std::size_t i = 0; i < estimates.poses.size(); ++i) {
    const Pose3& a = estimates.poses[i].pose;
    const Pose3& b = recorded_->track[i].estimate;
    ASSERT_TRUE(a.x_m == b.x_m && a.y_m == b.y_m && a.yaw_rad == b.yaw_rad) << "cycle " << i;  // bit for bit
  }
  EXPECT_EQ(estimates.poses.back().pose.x_m, recorded_->result.final_estimate.x_m);
}

TEST_F(Replay, AnotherEstimatorPartsFromTheRecordingAndSaysWhere) {
  behavior::MissionOptions other = options_;
  // The compass alone. Dead reckoning drifts too little over these 20 s to change the global
  // route's choices: its commands match the recording's.
  other.estimator = positioning::EstimatorKind::kCompass;
  Estimates estimates;
  const ReplayComparison c = replay(other, estimates);
  EXPECT_GT(c.commands_differing, 0);
  ASSERT_TRUE(c.first_difference_s.has_value());
  EXPECT_NE(c.first_difference.find("recorded"), std::string::npos);
}

TEST(ReplaySgm, AMissionWithSemiGlobalMatchingReplaysBitForBitAndSadPartsFromIt) {
  const auto path = std::filesystem::temp_directory_path() / ("stereonav_replay_sgm_" + std::to_string(::getpid()) + ".mcap");
  const sim::World world = sim::loadWorld("room");
  behavior::MissionOptions options = mission::defaultMissionOptions();
  options.survive.time_limit_s = 30;  // past the look-around turn, into the first arcs
  options.perception.matcher.kind = stereo::MatcherKind::kSgm;
  {
    Recorder recorder(path, {{"robot", "sim"}});
    mission::simulateMission(world, world.goal, options,
                             {.seed = 5, .keep_track = false, .observers = {&recorder}, .control = nullptr,
                              .on_truth = [&recorder](double t, const Pose3& p) { recorder.truth(t, p); },
                              .wrap_io = [&recorder](RobotIO& sim) { return recorder.wrap(sim); }, .faults = {}});
    recorder.close({{"status", "stopped"}});
  }
  const auto replayWith = [&](stereo::MatcherKind kind) {
    behavior::MissionOptions o = options;
    o.perception.matcher.kind = kind;
    const LogPlayer player(path);
    behavior::MissionControl control(false);
    ReplayRobotIO io(player, control, /*skip_first_goal=*/true);
    Estimates estimates;
    mission::runMission(io, world.start, world.goal, o,
                        mission::MissionRun{.keep_track = false, .observers = {&estimates}, .control = &control,
                                            .truth = nullptr, .on_truth = {}});
    return io.comparison();
  };
  const ReplayComparison same = replayWith(stereo::MatcherKind::kSgm);
  EXPECT_GT(same.commands, 50);
  EXPECT_EQ(same.commands_differing, 0) << same.first_difference;
  EXPECT_GT(replayWith(stereo::MatcherKind::kSad).commands_differing, 0) << "the matcher shapes the decisions";
  std::filesystem::remove(path);
}

TEST_F(Replay, ALogWithoutSensorFramesIsRefused) {
  const auto path = std::filesystem::temp_directory_path() / ("stereonav_replay_empty_" + std::to_string(::getpid()) + ".mcap");
  {
    io::mcap::Writer w(path);
    w.close();
  }
  EXPECT_THROW(LogPlayer{path}, Error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace stereonav::log
