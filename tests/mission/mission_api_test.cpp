// The mission through the library's public API: observers see it, a MissionControl steers it from
// another thread, and the reports are written by the library.
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "test_support.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/mission/simulated_mission.hpp"

namespace stereonav::mission {
namespace {

using behavior::CycleRecord;
using behavior::MissionControl;
using behavior::MissionStatus;

const char* kLongRoom = "bounds: [0, 0, 12, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 11, y: 2}\n";

behavior::MissionOptions quickOptions() {
  behavior::MissionOptions o = defaultMissionOptions();
  o.calibrate_compass = false;  // the turn is exercised by the behaviour tests; here it only costs time
  return o;
}

/// Counts cycles, frames, plans and ends; lets a test wait for a cycle count from another thread.
class CountingObserver final : public behavior::MissionObserver {
 public:
  void onCycle(const CycleRecord& c) override {
    {
      const std::lock_guard lock(mutex_);
      last_ = c;
      ++cycles_;
    }
    changed_.notify_all();
  }
  void onFrame(const behavior::FrameRecord& f) override {
    ++frames;
    EXPECT_NE(f.left, nullptr);
    EXPECT_NE(f.disparity, nullptr);
    EXPECT_NE(f.window, nullptr);
  }
  void onPlan(const behavior::PlanRecord& p) override {
    ++plans;
    ASSERT_NE(p.plan, nullptr);
    EXPECT_EQ(p.plan->verdicts.size(), p.planner->arcs().size());  // one verdict per arc: why each was not taken
  }
  void onEnd(const behavior::MissionResult& r, const mapping::WorldGrid&) override {
    ++ends;
    end_status = r.status;
  }
  long waitForCycles(long n) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return cycles_ >= n; });
    return cycles_;
  }
  long cycles() const {
    const std::lock_guard lock(mutex_);
    return cycles_;
  }
  std::atomic<int> frames{0}, plans{0}, ends{0};
  MissionStatus end_status = MissionStatus::kRunning;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  long cycles_ = 0;
  CycleRecord last_;
};

TEST(MissionApi, AStopFromAnotherThreadEndsTheMissionWithinOneCycleAndTheReportsAreComplete) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  const behavior::MissionOptions options = quickOptions();
  CountingObserver counter;
  MissionControl control;
  std::atomic<long> cycles_at_stop{-1};
  std::thread operator_thread([&] {
    counter.waitForCycles(40);  // driving by then
    cycles_at_stop = counter.cycles();
    control.stop();
  });
  const MissionOutcome m = simulateMission(
      world, world.goal, options, {.seed = 2, .keep_track = true, .observers = {&counter}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  operator_thread.join();

  EXPECT_EQ(m.result.status, MissionStatus::kStopped) << m.result.reason;
  EXPECT_LE(counter.cycles(), cycles_at_stop + 1);  // the cycle under way finishes, no further one
  EXPECT_GE(counter.cycles(), cycles_at_stop);
  EXPECT_EQ(counter.ends, 1);
  EXPECT_EQ(counter.end_status, MissionStatus::kStopped);
  EXPECT_GT(counter.frames, 0);
  EXPECT_EQ(counter.plans.load(), counter.frames.load());
  EXPECT_FALSE(m.success());
  EXPECT_GT(m.goal_error_m, 1.0);  // stopped far from the goal
  EXPECT_TRUE(std::isfinite(m.result.final_estimate.x_m));

  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "stereonav_mission_api_stop";
  std::filesystem::remove_all(dir);
  writeRunReport(dir, RunReport{&world, world.name, 2, options, "", m, {}});
  const std::string json = test::readTextFile(dir / "report.json");
  EXPECT_NE(json.find("\"status\": \"stopped\""), std::string::npos) << json;
  EXPECT_EQ(json.back(), '\n');
  const std::string csv = test::readTextFile(dir / "trajectory.csv");
  EXPECT_EQ(static_cast<long>(std::count(csv.begin(), csv.end(), '\n')), counter.cycles() + 1);  // header + one per cycle
  EXPECT_NE(test::readTextFile(dir / "report.md").find("stopped"), std::string::npos);
  EXPECT_GT(io::readColourImage(dir / "map.png").width(), 100);
  std::filesystem::remove_all(dir);
}

TEST(MissionApi, AStopDuringTheCalibrationTurnEndsTheMission) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  MissionControl control;
  behavior::CallbackObserver stopper;
  long cycles = 0;
  stopper.cycle = [&](const CycleRecord& c) {
    ++cycles;
    EXPECT_EQ(c.layer, "calibrate");
    if (cycles == 5) control.stop();
  };
  const MissionOutcome m =
      simulateMission(world, world.goal, defaultMissionOptions(), {.seed = 1, .keep_track = false, .observers = {&stopper}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  EXPECT_EQ(m.result.status, MissionStatus::kStopped);
  EXPECT_EQ(cycles, 5);
}

TEST(MissionApi, AnEmergencyStopHoldsTheRobotAtOnceAndResumeDrivesOnToTheGoal) {
  const sim::World world = sim::parseWorld("bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 4.5, y: 2}\n", "room");
  MissionControl control;
  behavior::CallbackObserver op;
  long cycle = 0, held_at = -1;
  op.cycle = [&](const CycleRecord& c) {
    ++cycle;
    if (held_at < 0 && c.command.v_mps > 0.15) {  // driving at speed: stop now
      held_at = cycle;
      control.emergencyStop();
    } else if (held_at > 0 && cycle <= held_at + 30) {
      EXPECT_EQ(c.layer, "hold");
      EXPECT_EQ(c.command.v_mps, 0.0);  // at once, no ramp down
      EXPECT_EQ(c.command.omega_radps, 0.0);
      if (cycle == held_at + 30) control.resume();
    }
  };
  const MissionOutcome m =
      simulateMission(world, world.goal, quickOptions(), {.seed = 4, .keep_track = true, .observers = {&op}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  ASSERT_GT(held_at, 0);
  ASSERT_GT(static_cast<long>(m.track.size()), held_at + 40) << behavior::toString(m.result.status) << ": " << m.result.reason;
  // Standing still while held, after the first held cycle's braking.
  const Pose3& a = m.track[held_at + 2].truth;
  const Pose3& b = m.track[held_at + 29].truth;
  EXPECT_LT(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 0.005);
  EXPECT_GT(m.track.back().truth.x_m, b.x_m + 0.5);  // and drove on after the resume
  EXPECT_EQ(m.result.status, MissionStatus::kReached) << m.result.reason;
  EXPECT_TRUE(m.success());
}

TEST(MissionApi, ANewGoalReplacesTheOldOne) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  MissionControl control;
  behavior::CallbackObserver op;
  long cycle = 0;
  op.cycle = [&](const CycleRecord&) {
    if (++cycle == 20) {
      EXPECT_FALSE(control.setGoal({NAN, 1.0}).accepted);
      EXPECT_TRUE(control.setGoal({3.5, 1.2}).accepted);
    }
  };
  const MissionOutcome m =
      simulateMission(world, world.goal, quickOptions(), {.seed = 5, .keep_track = false, .observers = {&op}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  EXPECT_EQ(m.result.status, MissionStatus::kReached) << m.result.reason;
  EXPECT_EQ(m.goal_m, Eigen::Vector2d(3.5, 1.2));
  EXPECT_LT(m.goal_error_m, 0.2);
}

TEST(MissionApi, WaitingForGoalsTheRobotStandsUntilOneComesAndWaitsAgainAfterReachingIt) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  behavior::MissionOptions options = quickOptions();
  options.wait_for_goals = true;
  MissionControl control;
  behavior::CallbackObserver op;
  long cycle = 0, reached_at = -1;
  std::vector<std::string> layers;
  op.cycle = [&](const CycleRecord& c) {
    ++cycle;
    layers.push_back(c.layer);
    if (cycle <= 20) {
      EXPECT_EQ(c.layer, "wait");
      EXPECT_FALSE(c.has_goal);
      EXPECT_EQ(c.command.v_mps, 0.0);
    }
    if (cycle == 20) {
      EXPECT_TRUE(control.setGoal({3.0, 2.0}).accepted);
    }
    if (reached_at < 0 && c.goals_reached == 1) reached_at = cycle;
    if (reached_at > 0 && cycle == reached_at + 15) control.stop();  // stood there, waiting, for 1.5 s
  };
  const MissionOutcome m =
      simulateMission(world, std::nullopt, options, {.seed = 3, .keep_track = true, .observers = {&op}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  EXPECT_EQ(m.result.status, MissionStatus::kStopped) << m.result.reason;
  EXPECT_EQ(m.result.goals_reached, 1);
  ASSERT_GT(reached_at, 20);
  EXPECT_LT(m.goal_error_m, 0.2);
  for (long i = reached_at; i < static_cast<long>(layers.size()); ++i) EXPECT_EQ(layers[i], "wait") << "cycle " << i + 1;
  EXPECT_FALSE(m.shortest_m.has_value());  // no first goal to measure a path to
}

TEST(MissionApi, AGoalPixelGoesThroughTheLatestFramesDisparityOrIsRefusedWithTheReason) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  MissionControl control;
  const behavior::GoalAnswer early = control.setGoalPixel(320, 400);
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.reason.find("no frame"), std::string::npos);
  MissionControl without_pixels(/*pixel_goals=*/false);
  const behavior::GoalAnswer refused = without_pixels.setGoalPixel(320, 400);
  EXPECT_FALSE(refused.accepted);
  EXPECT_NE(refused.reason.find("no pixel goals"), std::string::npos) << refused.reason;
  behavior::CallbackObserver op;
  behavior::GoalAnswer outside, invalid, valid;
  bool asked = false;
  op.frame = [&](const behavior::FrameRecord& f) {
    if (asked) return;
    asked = true;
    outside = control.setGoalPixel(-1, 10);
    const DisparityImage& d = *f.disparity;
    int iu = -1, iv = -1, vu = -1, vv = -1;
    for (int v = d.height() - 1; v >= d.height() / 2 && (vu < 0 || iu < 0); --v)
      for (int u = d.width() / 4; u < 3 * d.width() / 4; ++u) {
        if (std::isfinite(d(u, v)) && vu < 0) vu = u, vv = v;
        if (!std::isfinite(d(u, v)) && iu < 0) iu = u, iv = v;
      }
    ASSERT_GE(vu, 0);
    ASSERT_GE(iu, 0);
    invalid = control.setGoalPixel(iu, iv);
    valid = control.setGoalPixel(vu, vv);
    control.stop();
  };
  simulateMission(world, world.goal, quickOptions(), {.seed = 1, .keep_track = false, .observers = {&op}, .control = &control, .on_truth = {}, .wrap_io = {}, .faults = {}});
  ASSERT_TRUE(asked);
  EXPECT_FALSE(outside.accepted);
  EXPECT_NE(outside.reason.find("outside"), std::string::npos);
  EXPECT_FALSE(invalid.accepted);
  EXPECT_NE(invalid.reason.find("no valid disparity"), std::string::npos);
  ASSERT_TRUE(valid.accepted) << valid.reason;
  // A floor pixel low in the image of a robot at (1, 2) looking along +x: a point ahead, on the axis.
  EXPECT_GT(valid.goal_m.x(), 1.3);
  EXPECT_LT(valid.goal_m.x(), 4.0);
  EXPECT_NEAR(valid.goal_m.y(), 2.0, 1.0);
}

/// How long after `person` first stood in the corridor ahead of the driving robot (0.3 to 1.5 m
/// ahead, their disc within 0.45 m of the way) the robot stood; nullopt if they never did. The
/// person walks undisturbed until then (people stop only within 0.3 m of the body).
std::optional<double> secondsToStandFor(const sim::Person& person, const std::vector<TrackRow>& track) {
  std::optional<double> entered_s;
  for (std::size_t k = 1; k < track.size(); ++k) {
    const TrackRow& r = track[k];
    if (entered_s) {
      if (r.command.v_mps == 0.0) return r.time_s - *entered_s;
      continue;
    }
    if (track[k - 1].command.v_mps <= 0.0) continue;
    const Eigen::Vector2d p = PlanarFrame(r.truth.planar()).toLocal(person.positionAt(person.speed_mps * r.time_s));
    if (p.x() > 0.3 && p.x() <= 1.5 && std::abs(p.y()) <= 0.45 + person.radius_m) entered_s = r.time_s;
  }
  return std::nullopt;
}

// Issue 19: a person crossing the way at 1.2 m/s is in the corridor ahead for under a second, and
// a pace at 0.3 m/s takes 0.67 s. While the robot drives, the pairs between the paces are watched
// (MissionOptions::watch_between_paces): it stands within 0.3 s of the person stepping in, where
// with the paced frames alone it took 0.6 s.
TEST(MissionApi, APersonSteppingIntoTheWayStopsTheRobotBeforeTheNextPace) {
  const sim::World world = sim::parseWorld(
      "bounds: [0, 0, 9, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 8, y: 3}\n"
      "objects:\n  - person: {name: crosser, path: [[4.5, 0.6], [4.5, 5.4]], speed: 1.2}\n",
      "crossing");
  std::optional<double> stood_s[2];
  for (const bool watch : {true, false}) {
    behavior::MissionOptions options = defaultMissionOptions();
    options.estimator = positioning::EstimatorKind::kComplexVisual;  // a pair every 0.2 s, as by default
    options.watch_between_paces = watch;
    const MissionOutcome m = simulateMission(world, world.goal, options,
                                             {.seed = 1, .keep_track = true, .observers = {}, .control = nullptr, .on_truth = {},
                                              .wrap_io = {}, .faults = {}});
    EXPECT_TRUE(m.success()) << behavior::toString(m.result.status) << ": " << m.result.reason;
    stood_s[watch ? 0 : 1] = secondsToStandFor(world.people[0], m.track);
  }
  ASSERT_TRUE(stood_s[0] && stood_s[1]);
  // With the watch, two pairs 0.2 s apart (the second confirms the first); without it, the next pace.
  EXPECT_LE(*stood_s[0], 0.45);
  EXPECT_GT(*stood_s[1], 0.45);  // a scene where the paced frames alone are late
}

}  // namespace
}  // namespace stereonav::mission

namespace stereonav::mission {
namespace {

/// Watches every estimated pose of a mission.
class PoseWatcher final : public behavior::MissionObserver {
 public:
  void onCycle(const CycleRecord& c) override {
    ++cycles;
    finite = finite && std::isfinite(c.estimated.x_m) && std::isfinite(c.estimated.y_m) && std::isfinite(c.estimated.yaw_rad);
  }
  int cycles = 0;
  bool finite = true;
};

TEST(MissionApi, FaultsInjectedBetweenTheSimulatorAndTheStackAreDrawnFromTheSeed) {
  const sim::World world = sim::parseWorld("bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 4.5, y: 2}\n", "room");
  robot::FaultSpec faults;
  for (const char* f : {"compass_spike:share=0.2", "encoder_glitch:share=0.02", "camera_drop:share=0.3", "clock_jitter:magnitude=0.01"})
    faults.faults.push_back(robot::parseFaultFlag(f));
  const auto run = [&](std::uint64_t seed, PoseWatcher& watcher) {
    // With the compass's calibration turn: without it the start heading alone leaves 0.19 m here.
    return simulateMission(world, world.goal, defaultMissionOptions(),
                           {.seed = seed, .keep_track = true, .observers = {&watcher}, .control = nullptr, .on_truth = {},
                            .wrap_io = {}, .faults = faults});
  };
  PoseWatcher w1, w2;
  const MissionOutcome a = run(3, w1), b = run(3, w2);
  EXPECT_GT(a.faults_injected, 50);
  EXPECT_EQ(a.faults_injected, b.faults_injected);
  EXPECT_EQ(a.goal_error_m, b.goal_error_m);  // same seed, same faults, same mission
  ASSERT_EQ(a.track.size(), b.track.size());
  EXPECT_TRUE(w1.finite);
  EXPECT_GT(w1.cycles, 10);
  // Spiked compass readings are rejected, not believed: the mission still ends at its goal.
  EXPECT_TRUE(a.success()) << behavior::toString(a.result.status) << ": " << a.result.reason << ", " << a.goal_error_m << " m";
  EXPECT_GT(a.result.compass_rejected, 0);
}

/// Records how far the robot truly moved while its camera was dark, and how the cycles were led.
class DarkWatcher final : public behavior::MissionObserver {
 public:
  DarkWatcher(double from_s, double to_s) : from_s_(from_s), to_s_(to_s) {}
  void onCycle(const CycleRecord& c) override {
    // The first dark pair comes with the next frame the mission asks for, within half a second; the
    // robot stops once it has been blind for the grace.
    if (c.time_s > from_s_ + 0.5 + behavior::SurviveOptions{}.camera_blind_grace_s + 0.1 && c.time_s < to_s_) {
      ++dark_cycles;
      if (c.command.v_mps != 0.0 || c.command.omega_radps != 0.0) ++moving_in_dark;
      if (c.layer == "survive") ++survive_in_dark;
    }
  }
  int dark_cycles = 0, moving_in_dark = 0, survive_in_dark = 0;

 private:
  double from_s_, to_s_;
};

TEST(MissionApi, ADarkCameraStopsTheRobotUntilItSeesAgainAndTooLongADarknessEndsTheMission) {
  const sim::World world = sim::parseWorld(kLongRoom, "room");
  const auto run = [&](const char* fault, DarkWatcher& watcher) {
    robot::FaultSpec faults;
    faults.faults.push_back(robot::parseFaultFlag(fault));
    // With the compass's calibration turn (about 11 s): without it the start heading alone leaves
    // 0.2-0.6 m here.
    return simulateMission(world, world.goal, defaultMissionOptions(),
                           {.seed = 1, .keep_track = false, .observers = {&watcher}, .control = nullptr, .on_truth = {},
                            .wrap_io = {}, .faults = faults});
  };
  // Dark from 15 s to 25 s: the robot stands through it (the survive layer's stop), then drives on.
  DarkWatcher short_dark(15, 25);
  const MissionOutcome a = run("camera_black:from_s=15,to_s=25", short_dark);
  EXPECT_TRUE(a.success()) << behavior::toString(a.result.status) << ": " << a.result.reason << ", " << a.goal_error_m
                           << " m from the goal, estimate " << a.est_error_m << " m off";
  EXPECT_GT(short_dark.dark_cycles, 80);
  EXPECT_EQ(short_dark.moving_in_dark, 0);
  EXPECT_GE(short_dark.survive_in_dark, short_dark.dark_cycles - 1);  // the window's last cycle may see again
  // One camera lost for good: the mission ends as a sensor fault after the camera timeout, not at
  // a wall.
  DarkWatcher for_good(15, 1e9);
  const MissionOutcome b = run("camera_lost:from_s=15", for_good);
  EXPECT_EQ(b.result.status, MissionStatus::kSensorFault);
  EXPECT_EQ(b.result.reason, "camera blind for longer than the camera timeout");
  EXPECT_EQ(for_good.moving_in_dark, 0);
  EXPECT_FALSE(b.collision);
  EXPECT_NEAR(b.result.time_s, 15 + behavior::SurviveOptions{}.camera_timeout_s, 1.0);
}

TEST(MissionApi, PairsOutOfSyncAreNeitherMappedNorMeasuredAndAFaultFreeRunHasNone) {
  // camera_desync: the right image of a third of the pairs is the previous pair's. The pairs taken
  // while the robot moved are found out of sync (pair_sync.hpp) and left out, as blind ones are; the
  // robot drives to the goal on the others. Without the fault no pair is found out of sync. (The
  // built-in room: its furniture has the corners the check matches; a room of plain walls has too
  // few, and there the check decides nothing.)
  const sim::World world = sim::loadWorld("room");
  const auto run = [&](const char* fault) {
    robot::FaultSpec faults;
    if (fault) faults.faults.push_back(robot::parseFaultFlag(fault));
    // The robot's estimator (`run`'s default), complex_vo: a pair every other cycle, 0.2 s apart.
    // (Without the camera's heading changes a pair comes only with each map, 0.3 m apart, and two
    // views that far apart share too little to match: such a pair decides nothing.)
    behavior::MissionOptions options = defaultMissionOptions();  // with the turn, as for the dark camera
    options.estimator = positioning::EstimatorKind::kComplexVisual;
    return simulateMission(world, world.goal, options,
                           {.seed = 2, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {},
                            .wrap_io = {}, .faults = faults});
  };
  const MissionOutcome clean = run(nullptr);
  EXPECT_TRUE(clean.success()) << clean.result.reason;
  EXPECT_EQ(clean.result.pairs_out_of_sync, 0);
  const MissionOutcome desync = run("camera_desync:share=0.3");
  EXPECT_TRUE(desync.success()) << behavior::toString(desync.result.status) << ": " << desync.result.reason << ", "
                                << desync.goal_error_m << " m from the goal";
  EXPECT_FALSE(desync.collision);
  EXPECT_GT(desync.result.pairs_out_of_sync, 10) << desync.result.pairs_out_of_sync;
}

TEST(MissionApi, ARobotClockThatJumpsBackMakesTheSameMissionAsOneThatDoesNot) {
  // The board's clock set back 5 s at 15 s (a reboot's new epoch): every reading would be older than
  // the last good one for 5 s. The stack's clock takes it as a reset and the decisions are the same.
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  const auto run = [&](std::optional<const char*> fault) {
    robot::FaultSpec faults;
    if (fault) faults.faults.push_back(robot::parseFaultFlag(*fault));
    behavior::MissionOptions options = defaultMissionOptions();
    options.calibrate_compass = false;
    return simulateMission(world, world.goal, options,
                           {.seed = 3, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {},
                            .wrap_io = {}, .faults = faults});
  };
  const MissionOutcome plain = run(std::nullopt);
  const MissionOutcome jumped = run("clock_backwards:from_s=15,magnitude=5");
  EXPECT_EQ(plain.result.clock_resets, 0);
  EXPECT_EQ(jumped.result.clock_resets, 1);
  EXPECT_EQ(jumped.result.status, plain.result.status);
  EXPECT_EQ(jumped.result.cycles, plain.result.cycles);
  EXPECT_NEAR(jumped.result.time_s, plain.result.time_s, 1e-6);
  EXPECT_NEAR(jumped.result.final_estimate.x_m, plain.result.final_estimate.x_m, 1e-9);
  EXPECT_NEAR(jumped.result.final_estimate.y_m, plain.result.final_estimate.y_m, 1e-9);
  EXPECT_GT(plain.result.time_s, 20.0);  // the jump came while the robot drove
}

TEST(MissionApi, AStalledWheelStopsTheRobotAndAWheelStalledForGoodEndsTheMission) {
  const sim::World world = sim::parseWorld(kLongRoom, "long room");
  const auto run = [&](std::optional<const char*> fault) {
    robot::FaultSpec faults;
    if (fault) faults.faults.push_back(robot::parseFaultFlag(*fault));
    // With the compass's calibration turn (about 11 s), as in the dark-camera test.
    return simulateMission(world, world.goal, defaultMissionOptions(),
                           {.seed = 3, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {},
                            .wrap_io = {}, .faults = faults});
  };
  EXPECT_EQ(run(std::nullopt).result.wheel_stalls, 0);
  // The left wheel stands from 15 s to 16 s: the robot stops, stands, tries again, and arrives.
  const MissionOutcome once = run("wheel_stall:from_s=15,to_s=16");
  EXPECT_TRUE(once.success()) << behavior::toString(once.result.status) << ": " << once.result.reason << ", "
                              << once.goal_error_m << " m from the goal, estimate " << once.est_error_m << " m off";
  EXPECT_GE(once.result.wheel_stalls, 1);
  // Stalled from 15 s for good: five tries, then the mission ends, not at the time limit.
  const MissionOutcome for_good = run("wheel_stall:from_s=15");
  EXPECT_EQ(for_good.result.status, MissionStatus::kSensorFault);
  EXPECT_EQ(for_good.result.reason, "a wheel stalled again and again: the motors do not turn as commanded");
  EXPECT_EQ(for_good.result.wheel_stalls, 5);
  EXPECT_LT(for_good.result.time_s, 15 + 30);
  EXPECT_FALSE(for_good.collision);
}

}  // namespace
}  // namespace stereonav::mission

namespace stereonav::mission {
namespace {

// Issue 19: a person pacing to and fro across the robot's straight way to the goal. The robot sees
// the person as an obstacle and goes round (or waits): it reaches the goal without driving into the
// person, leaving the straight line by more than the person's half-width plus its own.
TEST(MissionApi, APersonPacingAcrossTheWayMakesTheRobotGoRoundOrWaitNotCollide) {
  const sim::World world = sim::parseWorld(
      "bounds: [0, 0, 8, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 7, y: 3}\n"
      "objects:\n  - person: {name: pacer, path: [[4, 2.3], [4, 3.7]], speed: 0.5}\n",
      "pacing");
  const MissionOutcome m = simulateMission(world, world.goal, defaultMissionOptions(),
                                           {.seed = 1, .keep_track = true, .observers = {}, .control = nullptr, .on_truth = {},
                                            .wrap_io = {}, .faults = {}});
  EXPECT_FALSE(m.collision) << m.collision->what << " at " << m.collision->time_s << " s, (" << m.collision->where.x() << ", " << m.collision->where.y() << ")";
  EXPECT_TRUE(m.success()) << behavior::toString(m.result.status) << ": " << m.result.reason;
  double off_line_m = 0, waited_s = 0;
  for (std::size_t k = 1; k < m.track.size(); ++k) {
    const TrackRow& r = m.track[k];
    if (std::abs(r.truth.x_m - 4.0) < 0.6) off_line_m = std::max(off_line_m, std::abs(r.truth.y_m - 3.0));
    if (r.truth.x_m > 1.5 && r.truth.x_m < 4.0 && r.command.v_mps == 0.0) waited_s += r.time_s - m.track[k - 1].time_s;
  }
  EXPECT_TRUE(off_line_m > 0.45 || waited_s > 1.0) << off_line_m << " m off the line, waited " << waited_s << " s";
}

// Issue 19: a person walking slowly towards the robot, a little to the left of its way, stops at
// the robot (0.3 m from its body), nearer than the camera's 0.46 m limit. The robot had seen them
// coming: with the tracker on it keeps them as an obstacle (moving_tracker.hpp) and goes round;
// with it off this mission ends in a collision.
// The look where people stood is off here: with it (on by default) the robot looks aside once, and
// so arrives 0.22 m short of the goal, inside its estimate's threshold, just after the person walked
// over it and left its cells obstacles (docs/planning.md, "Looking where people stood"); the next
// test has the look on.
TEST(MissionApi, APersonWhoStopsWhereTheCameraCannotSeeIsNotDrivenInto) {
  const sim::World world = sim::parseWorld(
      "bounds: [0, 0, 9, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 8, y: 3}\n"
      "objects:\n  - person: {name: walker, path: [[8.5, 3.25], [0.5, 3.25]], speed: 0.5}\n",
      "oncoming");
  behavior::MissionOptions options = defaultMissionOptions();
  options.estimator = positioning::EstimatorKind::kComplexVisual;  // as run and bench-nav by default
  ASSERT_TRUE(options.moving_tracker.enabled);                       // on by default
  behavior::lookForStandingPeople(options, false);
  const MissionOutcome m = simulateMission(world, world.goal, options,
                                           {.seed = 2, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {},
                                            .wrap_io = {}, .faults = {}});
  EXPECT_FALSE(m.collision) << m.collision->what << " at " << m.collision->time_s << " s";
  EXPECT_TRUE(m.success()) << behavior::toString(m.result.status) << ": " << m.result.reason;
  EXPECT_GE(m.people.stops_robot_standing + m.people.stops_robot_moving, 1);  // the person did come up to it
  EXPECT_GE(m.result.moving_tracks, 1);
}

// Issue 19: the oncoming person of the test above, the goal to the right of their way. They stop
// at the robot, which turns away and leaves them beside it, out of the view, longer than their
// track is kept: with the look on (behavior::lookForStandingPeople) the robot stands, pans the head
// there, maps, and pans back before it drives on; off, it never looks aside standing.
TEST(MissionApi, WhereAPersonStoodOutOfViewIsLookedAtBeforeTheRobotDrivesOn) {
  const sim::World world = sim::parseWorld(
      "bounds: [0, 0, 9, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 8, y: 2}\n"
      "objects:\n  - person: {name: walker, path: [[8.5, 3.25], [0.5, 3.25]], speed: 0.5}\n",
      "oncoming");
  double first_look_s = 0;
  for (const bool on : {false, true}) {
    behavior::MissionOptions options = defaultMissionOptions();
    options.estimator = positioning::EstimatorKind::kComplexVisual;
    behavior::lookForStandingPeople(options, on);
    int look_cycles = 0, moving_look_cycles = 0;
    double widest_pan_rad = 0, first_look_s_seen = 0;
    behavior::CallbackObserver observer;
    observer.cycle = [&](const behavior::CycleRecord& c) {
      if (c.layer != "look where a person stood") return;
      if (look_cycles++ == 0) first_look_s_seen = c.time_s;
      moving_look_cycles += c.command.v_mps != 0 || c.command.omega_radps != 0;
      widest_pan_rad = std::max(widest_pan_rad, std::abs(c.command.pan_target_rad));
    };
    const MissionOutcome m = simulateMission(world, world.goal, options,
                                             {.seed = 2, .keep_track = false, .observers = {&observer}, .control = nullptr,
                                              .on_truth = {}, .wrap_io = {}, .faults = {}});
    EXPECT_FALSE(m.collision) << on << ": " << m.collision->what << " at " << m.collision->time_s << " s";
    EXPECT_TRUE(m.success()) << on << ": " << behavior::toString(m.result.status) << ": " << m.result.reason;
    EXPECT_EQ(m.result.looks_at_lost, on ? 1 : 0);
    EXPECT_EQ(look_cycles > 0, on);
    EXPECT_EQ(moving_look_cycles, 0) << "the robot stands while it looks";
    if (on) {
      EXPECT_GT(widest_pan_rad, 0.5) << "the head turned out of the view it had";
      first_look_s = first_look_s_seen;
    }
  }
  // Encoders silent from a look's start on (the same mission to then): it ends as a sensor fault
  // within the survive layer's timeout, not after the look.
  ASSERT_GT(first_look_s, 0.0);
  behavior::MissionOptions options = defaultMissionOptions();
  options.estimator = positioning::EstimatorKind::kComplexVisual;
  robot::FaultSpec faults;
  faults.faults.push_back(robot::parseFaultFlag("encoder_dropout:from_s=" + std::to_string(first_look_s)));
  const MissionOutcome m = simulateMission(world, world.goal, options,
                                           {.seed = 2, .keep_track = false, .observers = {}, .control = nullptr,
                                            .on_truth = {}, .wrap_io = {}, .faults = faults});
  EXPECT_EQ(m.result.status, behavior::MissionStatus::kSensorFault) << m.result.reason;
  EXPECT_LE(m.result.time_s, first_look_s + options.survive.sensor_timeout_s + 0.35);
}

}  // namespace
}  // namespace stereonav::mission

namespace stereonav::mission {
namespace {

// Issue 19: a robot held among people (a person pacing ahead, in view), then sent to a goal behind
// it to the right. Held for 14 s (MissionOptions::look_after_standing_s = 3 s), it stands and pans
// the head where its first arc takes the body before it turns there: someone may have walked up
// beside it while it stood, where the camera does not look (random:29:crowd). Held for 1.5 s, it
// turns at once.
TEST(MissionApi, AfterStandingAmongPeopleTheRobotLooksWhereItsTurnGoesBeforeTurning) {
  const sim::World world = sim::parseWorld(
      "bounds: [0, 0, 8, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 6.5, y: 3}\n"
      "objects:\n  - person: {name: pacer, path: [[5, 1.5], [5, 4.5]], speed: 0.5}\n",
      "pacer ahead");
  for (const double held_s : {14.0, 1.5}) {
    behavior::MissionOptions options = defaultMissionOptions();
    options.estimator = positioning::EstimatorKind::kComplexVisual;
    ASSERT_EQ(options.look_after_standing_s, 3.0);  // on by default
    MissionControl control;
    constexpr double kHoldAtS = 16.0;  // driving east since 12 s, after the compass's turn
    bool held = false;
    std::optional<double> resumed_s, look_s, drove_after_resume_s;
    int moving_look_cycles = 0;
    double widest_pan_rad = 0;
    behavior::CallbackObserver op;
    op.cycle = [&](const behavior::CycleRecord& c) {
      if (c.time_s >= kHoldAtS && !held && !resumed_s) {
        control.emergencyStop();
        held = true;
      }
      if (c.time_s >= kHoldAtS + held_s && held) {
        control.resume();
        held = false;
        resumed_s = c.time_s;
        EXPECT_TRUE(control.setGoal({1.2, 2.0}).accepted);  // behind the robot, to its right
      }
      if (c.layer == "look where the turn goes") {
        if (!look_s) look_s = c.time_s;
        moving_look_cycles += c.command.v_mps != 0 || c.command.omega_radps != 0;
        widest_pan_rad = std::max(widest_pan_rad, std::abs(c.command.pan_target_rad));
      } else if (resumed_s && !drove_after_resume_s && c.command.v_mps != 0) {
        drove_after_resume_s = c.time_s;
      }
    };
    const MissionOutcome m = simulateMission(world, world.goal, options,
                                             {.seed = 2, .keep_track = false, .observers = {&op}, .control = &control,
                                              .on_truth = {}, .wrap_io = {}, .faults = {}});
    EXPECT_FALSE(m.collision) << held_s << " s held: " << m.collision->what << " at " << m.collision->time_s << " s";
    EXPECT_TRUE(m.success()) << held_s << " s held: " << behavior::toString(m.result.status) << ": " << m.result.reason;
    ASSERT_TRUE(resumed_s && drove_after_resume_s) << held_s << " s held";
    if (held_s > options.look_after_standing_s) {
      EXPECT_EQ(m.result.looks_after_standing, 1);
      ASSERT_TRUE(look_s);
      EXPECT_GE(*look_s, *resumed_s);
      EXPECT_LT(*look_s, *drove_after_resume_s) << "the look comes before the turn";
      EXPECT_EQ(moving_look_cycles, 0) << "the robot stands while it looks";
      EXPECT_GT(widest_pan_rad, 0.5) << "the head turned out of the view it had";
    } else {
      EXPECT_EQ(m.result.looks_after_standing, 0);
      EXPECT_FALSE(look_s);
    }
  }
}

}  // namespace
}  // namespace stereonav::mission
