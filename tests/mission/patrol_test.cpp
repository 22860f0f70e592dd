// The soak's patrol: goal after goal in one mission, sampled against the truth; its inputs refused
// in one line; its trend figures; its report.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "test_support.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/mission/patrol.hpp"
#include "stereonav/mission/setup.hpp"

namespace stereonav::mission {
namespace {

const char* kRoom = "bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 5, y: 2}\n";

/// With the calibration turn: the turns at each goal are where an uncalibrated compass misleads.
behavior::MissionOptions quickOptions() { return defaultMissionOptions(); }

SimulatedMissionOptions withSeed(std::uint64_t seed) {
  SimulatedMissionOptions o;
  o.seed = seed;
  return o;
}

TEST(PatrolInput, GoalsAreParsed) {
  EXPECT_TRUE(parsePatrolGoals("random", 3).waypoints.empty());
  EXPECT_EQ(parsePatrolGoals("random", 3).count, 0);
  EXPECT_EQ(parsePatrolGoals("random:7", 3).count, 7);
  EXPECT_EQ(parsePatrolGoals("random:7", 3).seed, 3u);
  const PatrolGoals loop = parsePatrolGoals("1,2;3.5,-1", 1);
  ASSERT_EQ(loop.waypoints.size(), 2u);
  EXPECT_EQ(loop.waypoints[1], Eigen::Vector2d(3.5, -1));
  for (const char* bad : {"", "random:0", "random:x", "random:3x", "1,2", "1,2;abc", "1,2;3,4,5", "1,2;nan,1", "1,2;;3,4"}) {
    try {
      parsePatrolGoals(bad, 1);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--goals"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(PatrolInput, DurationsAreParsed) {
  EXPECT_DOUBLE_EQ(parseDurationSeconds("2h"), 7200);
  EXPECT_DOUBLE_EQ(parseDurationSeconds("120min"), 7200);
  EXPECT_DOUBLE_EQ(parseDurationSeconds("7200s"), 7200);
  EXPECT_DOUBLE_EQ(parseDurationSeconds("90"), 90);
  for (const char* bad : {"", "0", "-5", "2days", "1e308h", "nan", "h", "2hx"}) {
    EXPECT_THROW(parseDurationSeconds(bad), Error) << bad;
  }
}

TEST(PatrolTrend, GrowthAndCreepComeFromTheFirstAndLastWindows) {
  std::vector<PatrolSample> samples;
  for (int k = 1; k <= 30; ++k) {  // 30 one-minute samples: memory +10 %, cycle time 2 ms then 3 ms
    PatrolSample s;
    s.time_s = 60.0 * k;
    s.rss_mb = k == 30 ? 110 : 100;
    s.mean_cycle_ms = k <= 10 ? 2.0 : 3.0;
    s.cycles = 600;
    s.est_error_m = 0.01 * k;
    s.heading_error_deg = k == 12 ? 4.0 : 1.0;
    samples.push_back(s);
  }
  const PatrolTrend t = patrolTrend(samples, 600);
  EXPECT_DOUBLE_EQ(t.rss_growth_pct, 10.0);
  EXPECT_DOUBLE_EQ(t.cycle_first_ms, 2.0);
  EXPECT_DOUBLE_EQ(t.cycle_last_ms, 3.0);
  EXPECT_DOUBLE_EQ(t.cycle_change_pct, 50.0);
  EXPECT_DOUBLE_EQ(t.max_est_error_m, 0.30);
  EXPECT_DOUBLE_EQ(t.max_heading_error_deg, 4.0);
}

TEST(Patrol, DrivesTheLoopAndSamplesIt) {
  const sim::World world = sim::parseWorld(kRoom, "room");
  PatrolOptions p;
  p.goals = parsePatrolGoals("5,2;1,2", 1);
  p.duration_s = 85;
  p.sample_period_s = 10;
  const PatrolOutcome out = runPatrol(world, quickOptions(), p, withSeed(4));
  EXPECT_TRUE(out.completed);
  EXPECT_EQ(out.verdict(), "passed");
  ASSERT_GE(out.legs.size(), 3u) << "4 m legs at 0.3 m/s: three in the 70 s after the turn";
  for (std::size_t i = 0; i < out.legs.size(); ++i) {
    EXPECT_EQ(out.legs[i].goal_m, p.goals.waypoints[i % 2]) << "leg " << i;
    if (i + 1 < out.legs.size()) {
      EXPECT_TRUE(out.legs[i].success()) << "leg " << i << " " << out.legs[i].goal_error_m;
      EXPECT_GT(out.legs[i].path_m, 3.0);
      EXPECT_NEAR(*out.legs[i].shortest_m, 4.0, 0.3);
    }
  }
  ASSERT_GE(out.samples.size(), 6u);
  for (std::size_t k = 0; k < out.samples.size(); ++k) {
    const PatrolSample& s = out.samples[k];
    if (k > 0) {
      EXPECT_GT(s.time_s, out.samples[k - 1].time_s);
    }
    EXPECT_GT(s.cycles, 0);
    EXPECT_GT(s.mean_cycle_ms, 0);
    EXPECT_GE(s.worst_cycle_ms, s.mean_cycle_ms);
    EXPECT_LT(s.est_error_m, 0.2);
#ifdef __linux__
    EXPECT_GT(s.rss_mb, 1.0);
#endif
  }
  EXPECT_GE(out.samples.back().time_s, 85.0);
  EXPECT_GT(out.samples.back().distance_m, 9.0);

  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "stereonav_patrol_report";
  std::filesystem::remove_all(dir);
  writePatrolReport(dir, out, world, 4, "complex_vo");
  const std::string summary = test::readTextFile(dir / "summary.json");
  EXPECT_NE(summary.find("\"verdict\": \"passed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"rss_growth_pct\""), std::string::npos);
  const std::string samples = test::readTextFile(dir / "samples.csv");
  EXPECT_EQ(std::count(samples.begin(), samples.end(), '\n'), static_cast<long>(out.samples.size()) + 1);
  EXPECT_TRUE(std::filesystem::file_size(dir / "soak.png") > 1000);
  EXPECT_TRUE(std::filesystem::file_size(dir / "map.png") > 1000);
  std::filesystem::remove_all(dir);
}

TEST(Patrol, RandomGoalsAreFreeApartAndTheSameForTheSameSeed) {
  const sim::World world = sim::parseWorld(kRoom, "room");
  PatrolOptions p;
  p.goals = parsePatrolGoals("random:2", 9);
  p.duration_s = 600;
  const PatrolOutcome a = runPatrol(world, quickOptions(), p, withSeed(2));
  EXPECT_TRUE(a.completed) << a.verdict();
  ASSERT_EQ(a.legs.size(), 2u) << "random:2 ends after its two legs";
  EXPECT_LT(a.mission.result.time_s, 600);
  EXPECT_GE((a.legs[0].goal_m - Eigen::Vector2d(1, 2)).norm(), p.goals.min_leg_m);
  EXPECT_GE((a.legs[1].goal_m - a.legs[0].goal_m).norm(), p.goals.min_leg_m);
  for (const PatrolLeg& l : a.legs) {
    EXPECT_TRUE(world.inside(l.goal_m.x(), l.goal_m.y()));
    EXPECT_TRUE(l.success()) << l.goal_error_m;
  }
  const PatrolOutcome b = runPatrol(world, quickOptions(), p, withSeed(2));
  ASSERT_EQ(b.legs.size(), a.legs.size());
  for (std::size_t i = 0; i < a.legs.size(); ++i) {
    EXPECT_EQ(b.legs[i].goal_m, a.legs[i].goal_m);
    EXPECT_EQ(b.legs[i].goal_error_m, a.legs[i].goal_error_m) << "same seed, same run";
  }
}

TEST(Patrol, AStopFromOutsideIsNotAPass) {
  const sim::World world = sim::parseWorld(kRoom, "room");
  PatrolOptions p;
  p.goals = parsePatrolGoals("5,2;1,2", 1);
  p.duration_s = 600;
  behavior::MissionControl control(false);
  behavior::CallbackObserver stopper;
  stopper.cycle = [&](const behavior::CycleRecord& c) {
    if (c.time_s > 20) control.stop();
  };
  SimulatedMissionOptions run = withSeed(1);
  run.observers = {&stopper};
  run.control = &control;
  const PatrolOutcome out = runPatrol(world, quickOptions(), p, run);
  EXPECT_FALSE(out.completed);
  EXPECT_FALSE(out.passed());
  EXPECT_NE(out.verdict().find("stopped from outside"), std::string::npos) << out.verdict();
  ASSERT_EQ(out.samples.size(), 1u) << "an end inside the first period still gives its sample";
  EXPECT_GT(out.samples[0].cycles, 0);
}

TEST(Patrol, AWaypointInAWallIsRefused) {
  const sim::World world = sim::parseWorld(kRoom, "room");
  PatrolOptions p;
  p.goals = parsePatrolGoals("5,2;9,9", 1);
  EXPECT_THROW(runPatrol(world, quickOptions(), p, withSeed(1)), Error);
}

}  // namespace
}  // namespace stereonav::mission
