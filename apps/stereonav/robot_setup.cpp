#include "robot_setup.hpp"

#include <cmath>
#include <numbers>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::app {

void addRobotErrorFlags(CLI::App& cmd, sim::RobotErrors& e) {
  cmd.add_option("--ed", e.ed, "simulated wheels: actual right/left diameter ratio (UMBmark Ed)")->capture_default_str();
  cmd.add_option("--eb", e.eb, "simulated wheel base: actual/nominal (UMBmark Eb)")->capture_default_str();
  cmd.add_option("--slip", e.slip_sigma, "random slip: std of each wheel's travel error after 1 m")->capture_default_str();
  cmd.add_option_function<double>(
         "--compass-noise-deg", [&e](double deg) { e.compass_noise_rad = deg * std::numbers::pi / 180.0; },
         "compass heading noise (std) [deg]")
      ->default_str(fmt::format("{:.2f}", e.compass_noise_rad * 180.0 / std::numbers::pi));
  cmd.add_option("--hard-iron-x", e.compass_hard_iron_x, "compass hard-iron offset, body x [earth field]")->capture_default_str();
  cmd.add_option("--hard-iron-y", e.compass_hard_iron_y, "compass hard-iron offset, body y [earth field]")->capture_default_str();
}

void addComplexPositioningFlags(CLI::App& cmd, positioning::ComplexOptions& options, bool trend_by_default) {
  cmd.add_option("--averaging-distance", options.averaging_distance_m,
                 "complex positioning: the distance eq. 8's mean is taken over [m]")
      ->capture_default_str();
  cmd.add_option_function<double>(
         "--gate-deg", [&options](double deg) { options.gate_rad = degToRad(deg); },
         fmt::format("complex positioning: reject a compass correction this far from the running one [deg] (default {:.0f})",
                     radToDeg(options.gate_rad)))
      ->check(CLI::Range(0.1, 180.0));
  if (trend_by_default) {
    cmd.add_flag("!--plain-mean", options.follow_trend,
                 "complex positioning: the paper's plain mean of eq. 8 instead of the corrections' trend");
  } else {
    cmd.add_flag("--trend", options.follow_trend,
                 "complex positioning: follow the corrections' trend instead of the paper's plain mean of eq. 8");
  }
}

void addRobotConfigFlag(CLI::App& cmd, std::string& path) {
  CLI::Option* opt = cmd.add_option("--config", path,
                                    "robot config YAML: estimator, its options, calibrated odometry (docs/formats.md)");
  for (const char* name : {"--estimator", "--averaging-distance", "--gate-deg", "--plain-mean", "--trend"})
    if (CLI::Option* other = cmd.get_option_no_throw(name)) opt->excludes(other);
}

config::RobotConfig robotConfig(const std::string& path, const config::RobotConfig& flags) {
  if (!path.empty()) return config::loadRobotConfig(path, flags);  // validated there
  flags.validate();
  return flags;
}

positioning::OdometryGeometry nominalOdometry(const sim::RobotGeometry& robot) {
  positioning::OdometryGeometry odo;
  odo.wheel_base_m = robot.wheel_base_m;
  odo.left_wheel_radius_m = odo.right_wheel_radius_m = robot.wheel_radius_m;
  odo.ticks_per_rev = robot.encoder_ticks_per_rev;
  odo.counter_bits = robot.encoder_counter_bits;
  return odo;
}

void forEachCsvRow(const std::string& path, const char* flag, const char* header,
                   const std::function<void(const std::string&, int)>& row) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{} '{}': no such file or not readable", flag, path));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.starts_with(header)) continue;
    row(line, n);
  }
}

std::vector<WheelCommand> readWheelCommands(const std::string& path, const char* flag) {
  std::vector<WheelCommand> out;
  forEachCsvRow(path, flag, "duration", [&](const std::string& line, int n) {
    std::istringstream row(line);
    WheelCommand c;
    char k1 = 0, k2 = 0;
    if (!(row >> c.duration_s >> k1 >> c.left_mps >> k2 >> c.right_mps) || k1 != ',' || k2 != ',' ||
        !(c.duration_s > 0) || !std::isfinite(c.left_mps) || !std::isfinite(c.right_mps)) {
      throw Error(fmt::format("{} '{}' line {}: expected duration_s,left_mps,right_mps with duration > 0", flag, path, n));
    }
    out.push_back(c);
  });
  if (out.empty()) throw Error(fmt::format("{} '{}': no command rows (duration_s,left_mps,right_mps)", flag, path));
  return out;
}

Pose2 parsePose(const std::string& text, const char* flag) {
  std::istringstream in(text);
  Pose2 p;
  char c1 = 0, c2 = 0;
  double yaw_deg = 0;
  if (!(in >> p.x_m >> c1 >> p.y_m >> c2 >> yaw_deg) || c1 != ',' || c2 != ',' || !in.eof() || !std::isfinite(p.x_m) ||
      !std::isfinite(p.y_m) || !std::isfinite(yaw_deg)) {
    throw Error(fmt::format("{} '{}': write x,y,yaw_deg in metres and degrees, e.g. 1.5,2,30", flag, text));
  }
  p.yaw_rad = yaw_deg * std::numbers::pi / 180.0;
  return p;
}

Eigen::Vector2d parsePoint(const std::string& text, const char* flag) {
  std::istringstream in(text);
  double x = 0, y = 0;
  char c = 0;
  if (!(in >> x >> c >> y) || c != ',' || !in.eof() || !std::isfinite(x) || !std::isfinite(y)) {
    throw Error(fmt::format("{} '{}': write x,y in metres, e.g. 6.5,4", flag, text));
  }
  return {x, y};
}

}  // namespace stereonav::app
