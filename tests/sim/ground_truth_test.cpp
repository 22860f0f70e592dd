#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::sim {
namespace {

TEST(GroundTruth, TablesLowAndHighRampsAndSills) {
  const World w = loadWorld("table_ramp");
  const RobotGeometry robot;  // 0.50 m tall, 3 cm clearance
  const TraversabilityGrid g = trueTraversability(w, robot, 0.1);
  EXPECT_EQ(g.cells.width(), 90);
  EXPECT_EQ(g.at(2.6, 4.3), TrueCell::kObstacle);  // under the 0.45 m table: too low
  EXPECT_EQ(g.at(4.4, 3.0), TrueCell::kFree);      // under the 0.90 m table
  EXPECT_EQ(g.at(6.0, 1.4), TrueCell::kFree);      // on the ramp's plateau
  EXPECT_EQ(g.at(7.2, 3.0), TrueCell::kFree);      // the 2 cm sill is climbed
  EXPECT_EQ(g.at(6.0, 4.6), TrueCell::kObstacle);  // the crate
  EXPECT_EQ(g.at(0.5, 0.5), TrueCell::kFree);
  EXPECT_EQ(g.at(-1.0, 0.5), TrueCell::kObstacle);  // outside the world
  EXPECT_GT(g.ground_height(60, 14), 0.1f);         // the plateau is raised
  // A finer grid agrees where the coarse one is sure.
  const TraversabilityGrid fine = trueTraversability(w, robot, 0.05);
  EXPECT_EQ(fine.at(4.4, 3.0), TrueCell::kFree);
  EXPECT_EQ(fine.at(6.0, 4.6), TrueCell::kObstacle);
}

TEST(GroundTruth, ALowTopIsWhatHangsInTheBodysHeightAndNothingReachesTheFloor) {
  const World w = loadWorld("table_ramp");
  const RobotGeometry robot;
  EXPECT_TRUE(underLowTop(w, robot, {2.6, 4.3}));     // under the 0.45 m table top
  EXPECT_FALSE(underLowTop(w, robot, {2.025, 3.925}));  // its leg stands on the floor
  EXPECT_FALSE(underLowTop(w, robot, {4.4, 3.0}));    // under the 0.90 m table: above the body
  EXPECT_FALSE(underLowTop(w, robot, {6.0, 4.6}));    // the crate stands on the floor
  EXPECT_FALSE(underLowTop(w, robot, {0.5, 0.5}));    // open floor
  EXPECT_FALSE(underLowTop(w, robot, {-1.0, 0.5}));   // outside the world
}

TEST(GroundTruth, ShortestPathGoesRoundAWall) {
  const World open = parseWorld("bounds: [0, 0, 10, 6]\nstart: {x: 1, y: 3}\ngoal: {x: 9, y: 3}\n", "t");
  EXPECT_NEAR(*shortestPathLength(open, RobotGeometry{}), 8.0, 0.1);
  const World wall = parseWorld("bounds: [0, 0, 10, 6]\nstart: {x: 1, y: 3}\ngoal: {x: 9, y: 3}\n"
                                "objects:\n  - wall: {from: [5, 0], to: [5, 5]}\n", "t");
  const auto around = shortestPathLength(wall, RobotGeometry{});
  ASSERT_TRUE(around);
  EXPECT_GT(*around, 8.5);
  const World closed = parseWorld("bounds: [0, 0, 10, 6]\nstart: {x: 1, y: 3}\ngoal: {x: 9, y: 3}\n"
                                  "objects:\n  - wall: {from: [5, 0], to: [5, 6]}\n", "t");
  EXPECT_FALSE(shortestPathLength(closed, RobotGeometry{}));
}

TEST(RandomWorld, EverySeedIsReachableAndDeterministic) {
  for (const char* difficulty : {"easy", "default", "hard", "trap"}) {
    for (int seed = 1; seed <= 5; ++seed) {
      const std::string name = "random:" + std::to_string(seed) + ":" + difficulty;
      const World w = loadWorld(name);
      EXPECT_TRUE(goalReachable(w, RobotGeometry{})) << name;
      EXPECT_EQ(randomWorldYaml(*parseRandomWorldSpec(name)), randomWorldYaml(*parseRandomWorldSpec(name)));
    }
  }
  EXPECT_GT(loadWorld("random:3:hard").objects.size(), loadWorld("random:3:easy").objects.size());
  EXPECT_THROW(loadWorld("random:x"), Error);
  EXPECT_THROW(loadWorld("random:3:brutal"), Error);
}

TEST(RandomWorld, ATrapWorldPutsAPenOrADeadEndAcrossTheWayFromStartToGoal) {
  for (int seed = 1; seed <= 8; ++seed) {
    const std::string name = "random:" + std::to_string(seed) + ":trap";
    const World w = loadWorld(name);
    int back_walls = 0;
    for (const auto& o : w.objects) {
      if (o.label.find(" back") == std::string::npos) continue;
      ++back_walls;
      // The back wall stands across the straight line from start to goal: the line crosses its x
      // within the wall's y extent.
      const Eigen::Vector2d s(w.start.x_m, w.start.y_m), g = w.goal;
      const double t = (o.centre.x() - s.x()) / (g.x() - s.x());
      const double line_y = s.y() + t * (g.y() - s.y());
      double lo = 1e9, hi = -1e9;
      for (const Eigen::Vector2d& p : o.footprint) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
      EXPECT_GT(line_y, lo) << name;
      EXPECT_LT(line_y, hi) << name;
    }
    EXPECT_EQ(back_walls, 1) << name;
    // The shortest way round is longer than the straight line.
    const auto shortest = shortestPathLength(w, RobotGeometry{});
    ASSERT_TRUE(shortest) << name;
    EXPECT_GT(*shortest, 1.05 * (w.goal - Eigen::Vector2d(w.start.x_m, w.start.y_m)).norm()) << name;
  }
}

}  // namespace
}  // namespace stereonav::sim
