// Issue 19's moving obstacles: people in world files and random crowd worlds, walked by the
// simulator, seen by its cameras, stopped by the robot's body.
#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/sim/random_world.hpp"
#include "stereonav/sim/simulated_robot_io.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {
namespace {

const std::string kHeader = "name: t\nbounds: [0, 0, 8, 6]\nstart: {x: 1, y: 3, yaw_deg: 0}\ngoal: {x: 7, y: 3}\nobjects:\n";

std::string errorOf(const std::string& objects) {
  try {
    parseWorld(kHeader + objects, "test.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

SimulationOptions exactRobot() {
  SimulationOptions o;
  o.errors = RobotErrors{};
  return o;
}

TEST(People, APersonWalksRoundTheLoopOfItsWaypoints) {
  const World w = parseWorld(kHeader + "  - person: {name: walker, path: [[3, 1], [3, 5], [5, 5]], speed: 0.5}\n", "t");
  ASSERT_EQ(w.people.size(), 1u);
  const Person& p = w.people[0];
  EXPECT_EQ(p.label, "walker");
  EXPECT_DOUBLE_EQ(p.speed_mps, 0.5);
  EXPECT_DOUBLE_EQ(p.radius_m, 0.25);
  EXPECT_DOUBLE_EQ(p.height_m, 1.7);
  EXPECT_NEAR(p.loopLength(), 4 + 2 + std::hypot(2.0, 4.0), 1e-12);
  EXPECT_TRUE(p.positionAt(0).isApprox(Eigen::Vector2d(3, 1)));
  EXPECT_TRUE(p.positionAt(2).isApprox(Eigen::Vector2d(3, 3)));
  EXPECT_TRUE(p.positionAt(5).isApprox(Eigen::Vector2d(4, 5)));
  EXPECT_TRUE(p.positionAt(p.loopLength() + 2).isApprox(Eigen::Vector2d(3, 3)));  // round again
  EXPECT_TRUE(w.cylinders.empty());  // static truth leaves people out
  EXPECT_TRUE(w.objects.empty());
}

TEST(People, ABadWalkIsAnErrorNamingThePersonAndTheFix) {
  EXPECT_NE(errorOf("  - person: {path: [[3, 1]]}\n").find("objects[0].person.path: expected a list of 2 to 100 waypoints"),
            std::string::npos);
  EXPECT_NE(errorOf("  - person: {path: [[3, 1], [3]]}\n").find("objects[0].person.path[1]: expected a waypoint [x, y]"),
            std::string::npos);
  EXPECT_NE(errorOf("  - person: {path: [[3, 1], [3, 5]], pace: 2}\n").find("objects[0].person.pace: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("  - person: {path: [[3, 1], [3, 5]], speed: 0}\n").find("objects[0].person.speed"), std::string::npos);
  const std::string out = errorOf("  - person: {path: [[3, 1], [3, 9]]}\n");
  EXPECT_NE(out.find("objects[0].person.path[1]: (3.00, 9.00) lies outside the bounds"), std::string::npos) << out;
  const std::string through =
      errorOf("  - box: {name: crate, center: [4, 3], size: [0.6, 0.6, 0.5]}\n  - person: {path: [[4, 1], [4, 5]]}\n");
  EXPECT_NE(through.find("objects[1].person.path[0]: the walk from (4.00, 1.00) to (4.00, 5.00) passes within 0.25 m of 'crate'"),
            std::string::npos)
      << through;
  const std::string start = errorOf("  - person: {path: [[1.5, 3], [1.5, 5]]}\n");
  EXPECT_NE(start.find("the walk starts 0.50 m from the robot's start; it must start at least 0.75 m away"), std::string::npos)
      << start;
}

TEST(People, ThePersonMovesInTheSceneAndTheCamerasSeeIt) {
  const World w = parseWorld(kHeader + "  - person: {path: [[3, 1], [3, 5]], speed: 1.0}\n", "t");
  SimulatedRobotIO io(w, exactRobot());
  io.command(MotorCommand{});
  io.advance(2.0, false);
  ASSERT_EQ(io.scene().cylinders.size(), 1u);
  const CylinderSolid& c = io.scene().cylinders[0];
  EXPECT_NEAR(c.centre.x(), 3.0, 1e-9);
  EXPECT_NEAR(c.centre.y(), 3.0, 1e-6);  // 2 m walked
  EXPECT_EQ(c.material, Material::kFabric);
  // Straight ahead of the camera (the robot at (1, 3) facing +x), the first thing hit is the person's front.
  const StereoRenderer renderer(io.scene(), StereoCameraModel{});
  const RenderedStereo r = renderer.render(io.leftCameraToWorld(), 1);
  const int u = static_cast<int>(std::lround(r.geometry.cx_px)), v = static_cast<int>(std::lround(r.geometry.cy_px));
  const double along = io.leftCameraToWorld().translation().x();
  EXPECT_NEAR(r.depth(u, v), 3.0 - 0.25 - along, 0.05);
  EXPECT_EQ(io.peopleEvents().stops_robot_standing + io.peopleEvents().stops_robot_moving, 0);
}

TEST(People, APersonWalkingIntoAStandingRobotStopsThereAndIsCountedApart) {
  // The walk crosses the robot's place; the robot stands still.
  const World w = parseWorld(kHeader + "  - person: {path: [[1, 1], [1, 5]], speed: 1.0}\n", "t");
  SimulatedRobotIO io(w, exactRobot());
  io.command(MotorCommand{});
  io.advance(5.0, false);
  EXPECT_FALSE(io.robot().collision());
  EXPECT_EQ(io.peopleEvents().stops_robot_standing, 1);
  EXPECT_EQ(io.peopleEvents().stops_robot_moving, 0);
  const Eigen::Vector2d at = io.scene().cylinders[0].centre;
  EXPECT_NEAR(io.robot().clearanceTo(at) - 0.25, kPersonSpaceM, 0.011);  // waiting, just short of the body
  EXPECT_LT(at.y(), 3.0);
}

TEST(People, ARobotDrivingIntoAPersonCollidesWithThePerson) {
  // The person ambles away along the robot's way; the robot drives faster and runs into its back.
  const World w = parseWorld(kHeader + "  - person: {name: ambler, path: [[2, 3], [6, 3]], speed: 0.1}\n", "t");
  SimulatedRobotIO io(w, exactRobot());
  io.command(MotorCommand{0.4, 0.0, 0, 0});
  for (int i = 0; i < 100 && !io.robot().collision(); ++i) io.advance(0.1, false);
  ASSERT_TRUE(io.robot().collision());
  EXPECT_EQ(io.robot().collision()->what, "ambler");
  EXPECT_EQ(io.robot().collision()->kind, "person");
}

TEST(People, ACrowdWorldHasTwoToFourPeopleWalkingClearOfTheFurniture) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const RandomWorldSpec spec{.seed = seed, .difficulty = Difficulty::kCrowd};
    const std::string yaml = randomWorldYaml(spec);
    EXPECT_EQ(yaml, randomWorldYaml(spec));  // deterministic
    const World w = parseWorld(yaml, "crowd");  // parsing checks every walk against the furniture
    EXPECT_GE(w.people.size(), 2u) << seed;
    EXPECT_LE(w.people.size(), 4u) << seed;
    for (const Person& p : w.people) {
      EXPECT_GE(p.speed_mps, 0.5);
      EXPECT_LE(p.speed_mps, 1.2);
    }
  }
  EXPECT_EQ(parseRandomWorldSpec("random:3:crowd")->difficulty, Difficulty::kCrowd);
  EXPECT_TRUE(parseWorld(randomWorldYaml({.seed = 3, .difficulty = Difficulty::kDefault}), "d").people.empty());
}


TEST(People, WalksTooLongToCheckAmongTooManyObjectsAreRefusedBeforeTheyAreChecked) {
  std::string yaml = "bounds: [0, 0, 190, 190]\nstart: {x: 1, y: 1}\ngoal: {x: 3, y: 1}\nobjects:\n";
  for (int i = 0; i < 2000; ++i)
    yaml += fmt::format("  - box: {{center: [{:.1f}, {:.1f}], size: [0.3, 0.3, 0.3]}}\n", 5 + (i % 50) * 3.5, 20 + (i / 50) * 2.5);
  for (int k = 0; k < 20; ++k) yaml += fmt::format("  - person: {{path: [[2, {:.1f}], [189, {:.1f}]]}}\n", 3 + k * 0.3, 3 + k * 0.3);
  try {
    parseWorld(yaml, "crowded.yaml");
    FAIL() << "accepted 7.5 km of walks among 2000 boxes";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("20 people walking 7480 m among 2005 solids: too much to check"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace stereonav::sim
