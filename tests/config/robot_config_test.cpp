#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/config/robot_config.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::config {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseRobotConfig(yaml, "robot.yaml", {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(RobotConfig, KeysSetTheOptionsInTheirUnitsAndAbsentKeysKeepTheDefaults) {
  RobotConfig defaults;
  defaults.complex.follow_trend = true;  // e.g. the mission's default
  defaults.odometry.wheel_base_m = 0.3;
  const RobotConfig c = parseRobotConfig(
      "estimator: ekf\nodometry:\n  left_wheel_radius_m: 0.049\ncomplex: {gate_deg: 15, averaging_distance_m: 3}\n"
      "ekf: {compass_sigma_deg: 5, reacquire_after: 10}\nfield: {inclination_deg: 45}\n",
      "robot.yaml", defaults);
  EXPECT_EQ(c.estimator, positioning::EstimatorKind::kEkf);
  EXPECT_DOUBLE_EQ(c.odometry.left_wheel_radius_m, 0.049);
  EXPECT_DOUBLE_EQ(c.odometry.wheel_base_m, 0.3);  // absent: the default given
  EXPECT_NEAR(c.complex.gate_rad, 15 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(c.complex.averaging_distance_m, 3);
  EXPECT_TRUE(c.complex.follow_trend);
  EXPECT_NEAR(c.ekf.compass_sigma_rad, 5 * kDeg, 1e-12);
  EXPECT_EQ(c.ekf.reacquire_after, 10);
  // The expected field serves both estimators.
  EXPECT_NEAR(c.complex.field.inclination_rad, 45 * kDeg, 1e-12);
  EXPECT_NEAR(c.ekf.field.inclination_rad, 45 * kDeg, 1e-12);
}

TEST(RobotConfig, AnEmptyFileIsTheDefaults) {
  RobotConfig defaults;
  defaults.estimator = positioning::EstimatorKind::kCompass;
  const RobotConfig c = parseRobotConfig("# nothing\n", "robot.yaml", defaults);
  EXPECT_EQ(c.estimator, positioning::EstimatorKind::kCompass);
  EXPECT_DOUBLE_EQ(c.complex.gate_rad, defaults.complex.gate_rad);
}

TEST(RobotConfig, WrittenFileParsesBackToTheSameConfig) {
  RobotConfig c;
  c.estimator = positioning::EstimatorKind::kEkf;
  c.odometry.left_wheel_radius_m = 0.0498894047;
  c.complex.gate_rad = 12.5 * kDeg;
  c.complex.follow_trend = true;
  c.ekf.field_gate = false;
  const RobotConfig back = parseRobotConfig(robotConfigYaml(c), "written.yaml", {});
  EXPECT_EQ(back.estimator, c.estimator);
  EXPECT_DOUBLE_EQ(back.odometry.left_wheel_radius_m, c.odometry.left_wheel_radius_m);
  EXPECT_NEAR(back.complex.gate_rad, c.complex.gate_rad, 1e-9);
  EXPECT_NEAR(back.complex.reacquire_spread_rad, c.complex.reacquire_spread_rad, 1e-6);  // 6 digits in degrees
  EXPECT_TRUE(back.complex.follow_trend);
  EXPECT_FALSE(back.ekf.field_gate);
  // Only the sections asked for: an odometry-only file leaves the estimator to the command.
  const std::string odometry_only = robotConfigYaml(c, {"odometry"});
  EXPECT_EQ(odometry_only.find("estimator:"), std::string::npos);
  EXPECT_EQ(odometry_only.find("complex:"), std::string::npos);
  EXPECT_EQ(parseRobotConfig(odometry_only, "o.yaml", {}).estimator, positioning::EstimatorKind::kComplex);
}

TEST(RobotConfig, UpdatingTheOdometryKeepsTheOtherKeys) {
  positioning::OdometryGeometry odo;
  odo.wheel_base_m = 0.2612;
  const std::string text = withOdometry("estimator: ekf\ncomplex: {gate_deg: 15}\nodometry: {counter_bits: 32}\n", "r.yaml", odo);
  const RobotConfig c = parseRobotConfig(text, "r.yaml", {});
  EXPECT_EQ(c.estimator, positioning::EstimatorKind::kEkf);
  EXPECT_NEAR(c.complex.gate_rad, 15 * kDeg, 1e-12);
  EXPECT_EQ(c.odometry.counter_bits, 32);
  EXPECT_DOUBLE_EQ(c.odometry.wheel_base_m, 0.2612);
}

TEST(RobotConfig, BadFilesAreOneLineNamingFileLineAndKey) {
  EXPECT_EQ(errorOf("complex:\n  gate_deg: 400\n"), "config 'robot.yaml' line 2: complex.gate_deg: 400 is outside [0.1, 180]");
  EXPECT_EQ(errorOf("estimator: kalman\n"),
            "config 'robot.yaml' line 1: estimator: 'kalman': use one of dead_reckoning, compass, complex, ekf, complex_vo, ekf_vo");
  EXPECT_NE(errorOf("complex:\n  gaet_deg: 4\n").find("line 2: complex.gaet_deg: unknown key (expected one of: averaging_distance_m"),
            std::string::npos);
  EXPECT_NE(errorOf("colour: red\n").find("line 1: config.colour: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("complex: [1, 2\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("complex: 3\n").find("complex: expected a map of keys"), std::string::npos);
  EXPECT_NE(errorOf("complex: {follow_trend: maybe}\n").find("complex.follow_trend: 'maybe': write true or false"),
            std::string::npos);
  EXPECT_NE(errorOf("odometry: {ticks_per_rev: 2.5}\n").find("odometry.ticks_per_rev: 2.5 is not a whole number"),
            std::string::npos);
  EXPECT_NE(errorOf("complex: {gate_deg: .nan}\n").find("complex.gate_deg: .nan is not a finite number"), std::string::npos);
  // Rules across keys come from the options' own checks, still naming the file.
  EXPECT_NE(errorOf("odometry: {counter_bits: 40}\n").find("config 'robot.yaml': odometry.counter_bits = 40"), std::string::npos);
}

TEST(RobotConfig, TheRobotSectionNamesTheDevicesAndWritesBack) {
  const RobotConfig c =
      parseRobotConfig("robot:\n  port: /dev/ttyACM0\n  baud: 921600\n  camera: v4l2:/dev/video0,/dev/video2\n"
                       "  calib: calib.yaml\n",
                       "robot.yaml", {});
  EXPECT_EQ(c.robot.port, "/dev/ttyACM0");
  EXPECT_EQ(c.robot.baud, 921600);
  EXPECT_EQ(c.robot.camera, "v4l2:/dev/video0,/dev/video2");
  const RobotConfig back = parseRobotConfig(robotConfigYaml(c), "written.yaml", {});
  EXPECT_EQ(back.robot.port, c.robot.port);
  EXPECT_EQ(back.robot.baud, c.robot.baud);
  EXPECT_EQ(back.robot.camera, c.robot.camera);
  EXPECT_EQ(back.robot.calib, "calib.yaml");
  EXPECT_EQ(parseRobotConfig(robotConfigYaml(RobotConfig{}), "empty.yaml", {}).robot.port, "") << "no devices: empty";
  EXPECT_NE(errorOf("robot: {baud: 9600.5}\n").find("robot.baud: 9600.5 is not a whole number"), std::string::npos);
  EXPECT_NE(errorOf("robot: {serial: /dev/ttyUSB0}\n").find("robot.serial: unknown key"), std::string::npos);
}

TEST(RobotConfig, TheMatcherKeyChoosesTheStereoMatcherAndWritesBack) {
  EXPECT_EQ(parseRobotConfig("", "empty.yaml", {}).matcher, stereo::MatcherKind::kSad);
  RobotConfig flags;
  flags.matcher = stereo::MatcherKind::kSgm;
  EXPECT_EQ(parseRobotConfig("estimator: ekf\n", "robot.yaml", flags).matcher, stereo::MatcherKind::kSgm)
      << "a file without the key keeps the command's choice";
  const RobotConfig c = parseRobotConfig("matcher: sgm\n", "robot.yaml", {});
  EXPECT_EQ(c.matcher, stereo::MatcherKind::kSgm);
  EXPECT_EQ(parseRobotConfig(robotConfigYaml(c), "written.yaml", {}).matcher, stereo::MatcherKind::kSgm);
  EXPECT_NE(errorOf("matcher: bm\n").find("line 1: matcher: 'bm': use sad or sgm"), std::string::npos) << errorOf("matcher: bm\n");
}

TEST(RobotConfig, TheKeysForPeopleTurnTheirSettingsOffAndWriteBack) {
  // The tracker, the watch between the paces, the look where people stood: each on by default, off
  // by its key, written back; a value not a boolean is an error naming the key.
  struct Key {
    std::string name;
    bool RobotConfig::*field;
  };
  for (const Key& k : {Key{"moving_tracker", &RobotConfig::moving_tracker}, Key{"watch_between_paces", &RobotConfig::watch_between_paces},
                       Key{"look_where_people_stood", &RobotConfig::look_where_people_stood}}) {
    EXPECT_TRUE(parseRobotConfig("", "empty.yaml", {}).*k.field) << k.name;
    const RobotConfig c = parseRobotConfig(k.name + ": false\n", "robot.yaml", {});
    EXPECT_FALSE(c.*k.field) << k.name;
    EXPECT_FALSE(parseRobotConfig(robotConfigYaml(c), "written.yaml", {}).*k.field) << k.name;
    EXPECT_NE(errorOf(k.name + ": maybe\n").find(k.name), std::string::npos) << errorOf(k.name + ": maybe\n");
  }
}

TEST(RobotConfig, AMissingFileIsAnErrorNamingIt) {
  try {
    loadRobotConfig("/nonexistent/robot.yaml", {});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("config '/nonexistent/robot.yaml': no such file"), std::string::npos);
  }
}

}  // namespace
}  // namespace stereonav::config
