#pragma once
// The robot's configuration file (docs/formats.md): which positioning estimator runs (§II), its
// options, and the odometry the encoders are read with (the calibrated wheel radii and wheel base
// that `stereonav calibrate-odometry --write-config` produces). YAML, angles in degrees.
#include <initializer_list>
#include <string>
#include <string_view>

#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::config {

/// A real robot's devices (`run --robot serial`); the command line's --robot serial:PATH, --camera
/// and --calib override them.
struct RobotHardware {
  std::string port;   ///< the board's serial port (docs/protocol.md), e.g. /dev/ttyUSB0
  int baud = 115200;
  std::string camera; ///< the stereo source (docs/cameras.md), e.g. v4l2:/dev/video0,/dev/video2
  std::string calib;  ///< its calibration
};

struct RobotConfig {
  positioning::EstimatorKind estimator = positioning::EstimatorKind::kComplex;
  positioning::OdometryGeometry odometry;
  positioning::ComplexOptions complex;
  positioning::EkfOptions ekf;
  RobotHardware robot;
  stereo::MatcherKind matcher = stereo::MatcherKind::kSad;  ///< the stereo matcher the missions run
  bool moving_tracker = true;  ///< track what moves and plan round it (moving_tracker.hpp; docs/planning.md)
  bool watch_between_paces = true;  ///< behavior::watchForPeople (docs/planning.md)
  bool look_where_people_stood = true;  ///< behavior::lookForStandingPeople (docs/planning.md)
  void validate() const;
};

/// Parses a config; keys that are absent keep the values of `defaults`. Unknown keys, values out of
/// range and malformed YAML are an Error naming the file, line and key.
RobotConfig parseRobotConfig(std::string_view text, const std::string& source, const RobotConfig& defaults);
/// The text of the config file at `path`; Error when it is missing or unreadable.
std::string readRobotConfigFile(const std::string& path);
/// Reads the file at `path` and parses it.
RobotConfig loadRobotConfig(const std::string& path, const RobotConfig& defaults);
/// The config as a commented file: every key of the named sections (all: "estimator", "matcher",
/// "moving_tracker", "watch_between_paces", "look_where_people_stood", "odometry", "complex", "ekf", "field",
/// "robot"); it parses back to the same
/// config (to 6 significant digits in degrees).
std::string robotConfigYaml(const RobotConfig& config,
                            std::initializer_list<std::string_view> sections = {"estimator", "matcher", "moving_tracker",
                                                                                "watch_between_paces", "look_where_people_stood",
                                                                                "odometry", "complex", "ekf", "field", "robot"});

/// `text` (a config file's contents) with its odometry section set to `odometry`, the other keys kept
/// (comments are not: yaml-cpp does not keep them). A broken `text` is the Error parseRobotConfig
/// gives, so a bad file is reported, not rewritten.
std::string withOdometry(std::string_view text, const std::string& source, const positioning::OdometryGeometry& odometry);

}  // namespace stereonav::config
