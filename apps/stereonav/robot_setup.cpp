#include "robot_setup.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::app {

positioning::OdometryGeometry nominalOdometry(const sim::RobotGeometry& robot) {
  positioning::OdometryGeometry odo;
  odo.wheel_base_m = robot.wheel_base_m;
  odo.left_wheel_radius_m = odo.right_wheel_radius_m = robot.wheel_radius_m;
  odo.ticks_per_rev = robot.encoder_ticks_per_rev;
  odo.counter_bits = robot.encoder_counter_bits;
  return odo;
}

std::vector<WheelCommand> readWheelCommands(const std::string& path, const char* flag) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{} '{}': no such file or not readable", flag, path));
  std::vector<WheelCommand> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.starts_with("duration")) continue;
    std::istringstream row(line);
    WheelCommand c;
    char k1 = 0, k2 = 0;
    if (!(row >> c.duration_s >> k1 >> c.left_mps >> k2 >> c.right_mps) || k1 != ',' || k2 != ',' ||
        !(c.duration_s > 0) || !std::isfinite(c.left_mps) || !std::isfinite(c.right_mps)) {
      throw Error(fmt::format("{} '{}' line {}: expected duration_s,left_mps,right_mps with duration > 0", flag, path, n));
    }
    out.push_back(c);
  }
  if (out.empty()) throw Error(fmt::format("{} '{}': no command rows (duration_s,left_mps,right_mps)", flag, path));
  return out;
}

}  // namespace stereonav::app
