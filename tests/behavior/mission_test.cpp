// Whole missions in the simulator: the stack sees only RobotIO; the test reads the ground truth.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/sim/simulated_robot_io.hpp"

namespace stereonav::behavior {
namespace {

struct Outcome {
  MissionResult result;
  double goal_error_m;
  double driven_m;
  bool collided;
  double position_error_m, heading_error_rad;  ///< the final estimate against the truth
};

Outcome runMission(const std::string& yaml, MissionOptions o = {}, std::uint64_t seed = 3) {
  const sim::World w = sim::parseWorld(yaml, "test");
  sim::SimulationOptions so;
  so.seed = seed;
  sim::SimulatedRobotIO io(w, so);
  Mission mission(io, o, w.start, w.goal);
  const MissionResult r = mission.run();
  const Pose3& t = io.robot().truePose();
  return Outcome{r,
                 std::hypot(t.x_m - w.goal.x(), t.y_m - w.goal.y()),
                 io.robot().distanceTravelled(),
                 io.robot().collision().has_value(),
                 std::hypot(t.x_m - r.final_estimate.x_m, t.y_m - r.final_estimate.y_m),
                 angleDifference(r.final_estimate.yaw_rad, t.yaw_rad)};
}

TEST(Mission, ShortMissionInAnEmptyWorldReachesTheGoal) {
  const Outcome o = runMission("bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 4, y: 2.5}\n");
  EXPECT_EQ(o.result.status, MissionStatus::kReached) << o.result.reason;
  EXPECT_LT(o.goal_error_m, 0.2);
  EXPECT_FALSE(o.collided);
  EXPECT_TRUE(o.result.compass_calibrated);
  EXPECT_GT(o.result.frames, 5);
}

// A textured wall: a plain painted one is a known failure (docs/mission.md).
TEST(Mission, WallAcrossTheDirectLineIsGoneRound) {
  const Outcome o = runMission(
      "bounds: [0, 0, 7, 5]\nstart: {x: 1, y: 2.5, yaw_deg: 0}\ngoal: {x: 5.5, y: 2.5}\n"
      "objects:\n  - wall: {from: [3, 1.2], to: [3, 3.8], thickness: 0.2, height: 1.0, material: wood}\n");
  EXPECT_EQ(o.result.status, MissionStatus::kReached) << o.result.reason;
  EXPECT_LT(o.goal_error_m, 0.2);
  EXPECT_FALSE(o.collided);
  EXPECT_GT(o.driven_m, 4.5 + 0.3);  // longer than the blocked straight line
}

TEST(Mission, TheCameraKeepsTheHeadingWhereIronBendsTheCompassAtTheStart) {
  // An iron cabinet 1.3 m beside the start: the compass calibrated there is off by degrees (a
  // calibration at one place cannot tell the cabinet's field from the earth's), and the plain
  // estimator starts from it. complex_vo keeps the known start heading through the turn, turned by
  // what the camera measured.
  const std::string world =
      "bounds: [0, 0, 7, 5]\nstart: {x: 1.2, y: 2.5, yaw_deg: 0}\ngoal: {x: 5.5, y: 2.5}\nobjects:\n"
      "  - box: {center: [1.2, 1.0], size: [0.8, 0.4, 1.2], material: metal, ferrous: {strength: 8, radius: 0.5}}\n";
  MissionOptions visual;
  visual.estimator = positioning::EstimatorKind::kComplexVisual;
  const Outcome plain = runMission(world), camera = runMission(world, visual);
  EXPECT_EQ(camera.result.status, MissionStatus::kReached) << camera.result.reason;
  EXPECT_GT(camera.result.visual_used, 50);
  EXPECT_LT(std::abs(radToDeg(camera.heading_error_rad)), 1.0);
  EXPECT_LT(camera.position_error_m, 0.05);
  EXPECT_GT(plain.position_error_m, 2 * camera.position_error_m);
  EXPECT_EQ(plain.result.visual_used, 0);
}

TEST(Mission, UnreachableGoalEndsAsUnreachableInBoundedTime) {
  // The goal inside a closed pen.
  MissionOptions opt;
  opt.avoid.no_progress_s = 30;
  opt.survive.time_limit_s = 200;
  const Outcome o = runMission(
      "bounds: [0, 0, 7, 5]\nstart: {x: 1, y: 2.5, yaw_deg: 0}\ngoal: {x: 5, y: 2.5}\n"
      "objects:\n"
      "  - wall: {from: [4.2, 1.7], to: [5.8, 1.7], thickness: 0.15, height: 1.0}\n"
      "  - wall: {from: [4.2, 3.3], to: [5.8, 3.3], thickness: 0.15, height: 1.0}\n"
      "  - wall: {from: [4.2, 1.7], to: [4.2, 3.3], thickness: 0.15, height: 1.0}\n"
      "  - wall: {from: [5.8, 1.7], to: [5.8, 3.3], thickness: 0.15, height: 1.0}\n",
      opt);
  EXPECT_EQ(o.result.status, MissionStatus::kUnreachable) << o.result.reason;
  EXPECT_LT(o.result.time_s, 200);
  EXPECT_FALSE(o.collided);
}

TEST(Mission, GoalPickedByPixelLandsOnTheTruePointOfThatPixel) {
  const sim::World w = sim::loadWorld("room");
  const Pose3 robot{w.start.x_m, w.start.y_m, 0.05, w.start.yaw_rad, 0, 0};
  const double tilt = degToRad(30);
  const sim::RenderedStereo r = sim::StereoRenderer(w, sim::StereoCameraModel{}).render(
      geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, tilt), 1);
  stereo::StereoMatcher matcher(perception::robotMatcher());
  const DisparityImage d = matcher.compute(r.left, r.right);
  const mapping::FrameTransform level = mapping::cameraToLevel({}, 0.0, tilt, 0, 0, 0.05);
  const geometry::Transform cam_to_world = geometry::robotToWorld(robot) * geometry::cameraToRobot({}, 0.0, tilt);
  int checked = 0;
  for (const auto& [u, v] : {std::pair{320, 300}, {200, 400}, {450, 250}, {100, 330}}) {
    const auto p = perception::pixelToWorld(d, r.geometry, u, v, level, robot, 0.05);
    if (!p) continue;
    const double z = r.depth(u, v);  // the ground truth's point of that pixel
    const Eigen::Vector3d truth = cam_to_world * Eigen::Vector3d(z * (u - r.geometry.cx_px) / r.geometry.focal_px,
                                                                 z * (v - r.geometry.cy_px) / r.geometry.focal_px, z);
    EXPECT_LT((*p - truth).norm(), 0.1) << "pixel " << u << "," << v;
    ++checked;
  }
  EXPECT_GE(checked, 3);
  EXPECT_FALSE(perception::pixelToWorld(d, r.geometry, -1, 5, level, robot, 0.05));
  EXPECT_FALSE(perception::pixelToWorld(d, r.geometry, 700, 5, level, robot, 0.05));
}

/// The simulator whose encoders fall silent from `silent_from_s` on (a board gone quiet): the
/// frames go on, repeating the last reading with its old time.
class FallingSilent final : public RobotIO {
 public:
  FallingSilent(RobotIO& inner, double silent_from_s) : inner_(inner), from_s_(silent_from_s) {}
  void command(const MotorCommand& c) override { inner_.command(c); }
  SensorFrame advance(double dt_s, bool want_stereo) override {
    SensorFrame f = inner_.advance(dt_s, want_stereo);
    if (f.time_s < from_s_) {
      last_ = f.encoders;
    } else {
      f.encoders = last_;
      f.compass.reset();
    }
    return f;
  }

 private:
  RobotIO& inner_;
  double from_s_;
  EncoderReading last_;
};

TEST(Mission, SilentEncodersEndTheMissionAsASensorFaultWithinTheTimeout) {
  const sim::World w = sim::parseWorld("bounds: [0, 0, 8, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 7, y: 2}\n", "test");
  for (const double silent_from_s : {5.0, 16.0}) {  // during the calibration turn, and driving
    sim::SimulatedRobotIO sim_io(w, sim::SimulationOptions{});
    FallingSilent io(sim_io, silent_from_s);
    MissionOptions o;
    Mission mission(io, o, w.start, w.goal);
    const MissionResult r = mission.run();
    EXPECT_EQ(r.status, MissionStatus::kSensorFault) << silent_from_s << ": " << r.reason;
    EXPECT_EQ(r.reason, "encoders silent for longer than the sensor timeout");
    EXPECT_LE(r.time_s, silent_from_s + o.survive.sensor_timeout_s + 0.25) << "stopped within the time-out";
    EXPECT_TRUE(std::isfinite(r.final_estimate.x_m) && std::isfinite(r.final_estimate.yaw_rad));
  }
}

TEST(Mission, WithTheClearanceRuleTheHeadLooksRoundBeforeTheRobotDrives) {
  // The calibration turn looks 30 degrees down, which does not see the body's height 1.5 m away: with
  // the clearance rule those cells stay Unknown until the head looks round at the look-up tilt.
  const sim::World w = sim::parseWorld("bounds: [0, 0, 8, 8]\nstart: {x: 4, y: 4, yaw_deg: 0}\ngoal: {x: 6, y: 4}\n", "t");
  const auto passable_round_start = [&w](bool look_around) {
    sim::SimulationOptions so;
    so.seed = 5;
    sim::SimulatedRobotIO io(w, so);
    MissionOptions o;
    o.perception.require_clearance = true;
    o.look_around = look_around;
    Mission mission(io, o, w.start, w.goal);
    int passable = -1, look_around_cycles = 0;
    CallbackObserver observer;
    observer.cycle = [&](const CycleRecord& c) {
      look_around_cycles += c.layer == "look around";
      if (passable >= 0 || c.layer == "calibrate" || c.layer == "look around") return;
      passable = 0;  // the first cycle that drives: what the robot knows then, 16 directions 1.5 m out
      for (int k = 0; k < 16; ++k) {
        const double a = k * std::numbers::pi / 8;
        passable += mission.worldGrid().classAt(4 + 1.5 * std::cos(a), 4 + 1.5 * std::sin(a)) == mapping::CellClass::kPassable;
      }
    };
    mission.addObserver(observer);
    const MissionResult r = mission.run();
    EXPECT_EQ(r.status, MissionStatus::kReached) << r.reason;
    EXPECT_EQ(look_around_cycles > 0, look_around);
    return passable;
  };
  const int without = passable_round_start(false), with = passable_round_start(true);
  EXPECT_GE(with, 15) << "passable all round";
  EXPECT_LE(without, 4) << "only ahead, where the turn's last frames looked up close";
}

TEST(Mission, TheTrackToLookAtIsTheNearestStandingOneOutOfViewNotLookedAtYet) {
  // The robot at (2, 1) facing +y, the head straight ahead; tracks in the world frame.
  const Pose2 body{2, 1, std::numbers::pi / 2};
  const auto track = [](int id, double x, double y, float top_m) {
    mapping::MovingTrack t;
    t.id = id;
    t.position_m = {x, y};
    t.radius_m = 0.35;
    t.top_m = top_m;
    return t;
  };
  const auto look = [&](const std::vector<mapping::MovingTrack>& lost, std::vector<int> looked = {}) {
    return trackToLookAt(lost, body, 0.0, 1.2, 0.1, 2, looked);
  };
  // Behind (-y in the world), 0.8 m off the axis: the pan is the head's limit, 170 degrees right.
  const auto behind = look({track(4, 2, 0.2, 1.0)});
  ASSERT_TRUE(behind);
  EXPECT_EQ(behind->track_id, 4);
  EXPECT_NEAR(std::abs(behind->pan_rad), degToRad(170.0), 1e-9);
  // To the left (-x in the world): a quarter turn left.
  const auto left = look({track(5, 1.3, 1.0, 1.0)});
  ASSERT_TRUE(left);
  EXPECT_NEAR(left->pan_rad, std::numbers::pi / 2, 1e-9);
  // In view ahead, too far off, only holes in the disparity (never seen standing), looked at already: none.
  EXPECT_FALSE(look({track(6, 2, 1.9, 1.0)}));
  EXPECT_FALSE(look({track(7, 0.2, 1.0, 1.0)}));
  EXPECT_FALSE(look({track(8, 1.3, 1.0, 0.0f)}));
  EXPECT_FALSE(look({track(5, 1.3, 1.0, 1.0)}, {5}));
  // Two to look at: the nearer disc first; the head's pan decides what is in view.
  const auto nearer = look({track(9, 2.0, 0.0, 1.0), track(10, 2.6, 1.0, 1.0)});
  ASSERT_TRUE(nearer);
  EXPECT_EQ(nearer->track_id, 10);
  EXPECT_FALSE(trackToLookAt({track(10, 2.6, 1.0, 1.0)}, body, -std::numbers::pi / 2, 1.2, 0.1, 2, {}));
}

TEST(Mission, TheTurnToLookAtIsWhereASharpArcTakesTheBodyOutOfView) {
  const auto arc = [](double radius_m) {  // right turns: negative curvature
    planning::Arc a;
    a.curvature_per_m = -1.0 / radius_m;
    a.length_m = 1.0;
    return a;
  };
  // A 0.3 m radius has turned 2 rad after 0.6 m: its point there lies 1 rad to the right.
  const auto sharp = turnToLookAt(arc(0.3), 0.0, 0.6, 0.5);
  ASSERT_TRUE(sharp);
  EXPECT_NEAR(*sharp, -1.0, 1e-9);
  // A 2 m radius bends 0.15 rad there, in view; the head panned right sees the sharp turn too.
  EXPECT_FALSE(turnToLookAt(arc(2.0), 0.0, 0.6, 0.5));
  EXPECT_FALSE(turnToLookAt(arc(0.3), -0.7, 0.6, 0.5));
  // A straight arc never; a short arc's end stands for the point beyond it.
  planning::Arc straight;
  straight.length_m = 1.0;
  EXPECT_FALSE(turnToLookAt(straight, 0.0, 0.6, 0.5));
  planning::Arc short_sharp = arc(0.3);
  short_sharp.length_m = 0.3;
  const auto short_end = turnToLookAt(short_sharp, 0.0, 0.6, 0.45);  // 1 rad turned, 0.5 rad off
  ASSERT_TRUE(short_end);
  EXPECT_NEAR(*short_end, -0.5, 1e-9);
  EXPECT_FALSE(turnToLookAt(short_sharp, 0.0, 0.6, 0.6));
}

TEST(Mission, BadOptionsAreErrorsBeforeAnythingMoves) {
  const sim::World w = sim::parseWorld("bounds: [0, 0, 6, 4]\nstart: {x: 1, y: 2}\ngoal: {x: 4, y: 2}\n", "t");
  sim::SimulatedRobotIO io(w, sim::SimulationOptions{});
  MissionOptions o;
  o.pace_m = 0;
  EXPECT_THROW(Mission(io, o, w.start, w.goal), Error);
  EXPECT_THROW(Mission(io, MissionOptions{}, w.start, Eigen::Vector2d(std::nan(""), 0)), Error);
  EXPECT_EQ(io.robot().distanceTravelled(), 0.0);
}

}  // namespace
}  // namespace stereonav::behavior
