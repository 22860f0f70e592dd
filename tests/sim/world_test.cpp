#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseWorld(yaml, "test.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "name: t\nbounds: [0, 0, 6, 4]\nstart: {x: 1, y: 1}\ngoal: {x: 5, y: 3}\n";

TEST(World, EveryBuiltinWorldLoads) {
  const auto names = builtinWorldNames();
  ASSERT_EQ(names.size(), 5u);
  for (const std::string name : {"room", "corridor", "table_ramp", "ferrous"}) {
    const World w = loadWorld(name);
    EXPECT_EQ(w.name, name);
    EXPECT_FALSE(w.objects.empty()) << name;
    EXPECT_TRUE(w.inside(w.goal.x(), w.goal.y())) << name;
  }
  int ferrous = 0;
  for (const auto& o : loadWorld("ferrous").objects) ferrous += o.magnetic.has_value();
  EXPECT_GE(ferrous, 4);
}

TEST(World, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(errorOf(kHeader + "colour: red\n"),
            "world 'test.yaml' line 5: world.colour: unknown key (expected one of: name, bounds, wall_height, texture, "
            "lighting, magnetic_declination_deg, start, goal, objects)");
  EXPECT_NE(errorOf("name: t\nbounds: [0, 0, 6, 4]\ngoal: {x: 5, y: 3}\n").find("world.start: missing"),
            std::string::npos);
  const std::string negative = errorOf(kHeader + "objects:\n  - box: {center: [3, 2], size: [0.5, -1, 0.5]}\n");
  EXPECT_NE(negative.find("line 6: objects[0].box.size: every size must be > 0"), std::string::npos) << negative;
  const std::string nan = errorOf(kHeader + "objects:\n  - cylinder: {center: [3, 2], radius: .nan, height: 1}\n");
  EXPECT_NE(nan.find("objects[0].cylinder.radius: .nan is not a finite number"), std::string::npos) << nan;
  const std::string typo = errorOf(kHeader + "objects:\n  - box: {centre: [3, 2], size: [1, 1, 1]}\n");
  EXPECT_NE(typo.find("objects[0].box.centre: unknown key"), std::string::npos) << typo;
  const std::string kind = errorOf(kHeader + "objects:\n  - piano: {center: [3, 2]}\n");
  EXPECT_NE(kind.find("unknown object 'piano'"), std::string::npos) << kind;
  const std::string text = errorOf(kHeader + "objects:\n  - box: {center: [3, x], size: [1, 1, 1]}\n");
  EXPECT_NE(text.find("'x' is not a number"), std::string::npos) << text;
  EXPECT_NE(errorOf("bounds: [0, 0\n").find("not valid YAML"), std::string::npos);
}

TEST(World, AWorldTooLargeToAllocateIsAnErrorNamingTheBounds) {
  // Once an internal error ("image size must not be negative") after the ground truth's grids overflowed.
  const std::string huge = errorOf("bounds: [0, 0, 1e308, 5]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 3, y: 2}\n");
  EXPECT_NE(huge.find("line 1: bounds: the world may span at most 200 m a side"), std::string::npos) << huge;
  const std::string far = errorOf("bounds: [1e6, 0, 1000010, 5]\nstart: {x: 1000001, y: 2, yaw_deg: 0}\ngoal: {x: 1000003, y: 2}\n");
  EXPECT_NE(far.find("within +-10000 m of the origin"), std::string::npos) << far;
}

TEST(World, AWorldOfTooManyObjectsIsRefusedBeforeTheyAreBuilt) {
  std::string many = kHeader + "objects:\n";
  for (int i = 0; i < 10001; ++i) many += "  - box: {x: 3, y: 2, w: 0.1, h: 0.1}\n";
  const std::string e = errorOf(many);
  EXPECT_NE(e.find("objects: 10001 objects; a world holds at most 10000"), std::string::npos) << e;
}

TEST(World, AValueOfTheWrongShapeIsAnErrorNamingItsKey) {
  // Found by fuzz_world: a map where a word was expected escaped as yaml-cpp's "bad conversion"
  // (an internal error, exit 3).
  EXPECT_EQ(errorOf(kHeader + "objects:\n  - box: {center: [1, 2], size: [1, 1, 1], material: {x: 1}}\n"),
            "world 'test.yaml' line 6: objects[0].box.material: expected a word");
  EXPECT_EQ(errorOf("name: [a, b]\nbounds: [0, 0, 6, 4]\nstart: {x: 1, y: 1}\ngoal: {x: 5, y: 3}\n"),
            "world 'test.yaml' line 1: world.name: expected a word");
  EXPECT_EQ(errorOf(kHeader + "objects:\n  - {[box]: {center: [1, 2]}}\n"),
            "world 'test.yaml' line 6: objects[0]: expected one of box, cylinder, wall, table, ramp, sill, person as the key");
  EXPECT_EQ(errorOf(kHeader + "{a: 1}: 2\n"), "world 'test.yaml' line 5: world: expected a word as each key");
}

TEST(World, StartOrGoalInsideAnObstacleIsAnError) {
  const std::string in_box =
      errorOf(kHeader + "objects:\n  - box: {name: crate, center: [1, 1], size: [0.6, 0.6, 0.5]}\n");
  EXPECT_NE(in_box.find("line 3: start: (1.00, 1.00) lies inside or within 0.15 m of 'crate'"), std::string::npos)
      << in_box;
  EXPECT_NE(errorOf("bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 1}\ngoal: {x: 9, y: 3}\n").find("outside the bounds"),
            std::string::npos);
  // A table high enough to pass under is no obstacle for the start check at its middle... but its legs are.
  EXPECT_EQ(errorOf(kHeader + "objects:\n  - table: {center: [3, 2], size: [1, 1], height: 0.9}\n"), "");
}

TEST(World, RampsAndSillsAreTheGround) {
  const World w = parseWorld(kHeader +
                                 "objects:\n  - ramp: {center: [3, 2], yaw_deg: 0, slope_deg: 10, length: 1.0, "
                                 "width: 1.0, top_length: 0.5}\n  - sill: {from: [5, 0.5], to: [5, 1.5], height: 0.03}\n",
                             "t");
  const double rise = std::tan(10.0 * std::numbers::pi / 180.0);
  EXPECT_NEAR(w.groundHeight(2.25, 2.0), 0.5 * rise, 1e-9);  // half way up the slope (it starts at x = 1.75)
  EXPECT_NEAR(w.groundHeight(3.0, 2.0), rise, 1e-9);         // the plateau
  EXPECT_NEAR(w.groundHeight(3.75, 2.0), 0.5 * rise, 1e-9);  // half way down
  EXPECT_NEAR(w.groundHeight(3.0, 2.6), 0.0, 1e-12);          // beside it
  EXPECT_NEAR(w.groundHeight(5.0, 1.0), 0.03, 1e-12);
}

}  // namespace
}  // namespace stereonav::sim
