#pragma once
// What the simulator commands share: the odometry the stack believes for a robot, and wheel-command files.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stereonav/config/robot_config.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::app {

/// --ed --eb --slip --compass-noise-deg --hard-iron-x --hard-iron-y, bound to `errors` (the simulator's
/// truth, which the stack does not know); validated by the caller with errors.validate().
void addRobotErrorFlags(CLI::App& cmd, sim::RobotErrors& errors);

/// --averaging-distance, --gate-deg and --plain-mean / --trend, bound to complex positioning's
/// options (validated when the estimator is made). `trend_by_default` picks which of the two flags
/// the command offers.
void addComplexPositioningFlags(CLI::App& cmd, positioning::ComplexOptions& options, bool trend_by_default);

/// --config FILE (a robot config, docs/formats.md), bound to `path`. It cannot be combined with the
/// command's positioning flags (--estimator and the complex-positioning ones): put those in the file.
void addRobotConfigFlag(CLI::App& cmd, std::string& path);

/// `flags` overlaid by the file at `path` (none: `flags` as they are), validated. Throws Error naming
/// the file, or the option, that is wrong.
config::RobotConfig robotConfig(const std::string& path, const config::RobotConfig& flags);

/// The nominal encoder geometry of a robot (what its odometry believes before calibration).
positioning::OdometryGeometry nominalOdometry(const sim::RobotGeometry& robot);

/// "x,y,yaw_deg" (metres, degrees); `flag` names the option in errors.
Pose2 parsePose(const std::string& text, const char* flag);
/// "x,y" (metres).
Eigen::Vector2d parsePoint(const std::string& text, const char* flag);

struct WheelCommand {
  double duration_s = 0, left_mps = 0, right_mps = 0;
};

/// Calls row(line, line_number) for each data line of a small CSV file: empty lines, # comments and a
/// header starting with `header` are skipped. `flag` names the option in errors (missing file).
void forEachCsvRow(const std::string& path, const char* flag, const char* header,
                   const std::function<void(const std::string&, int)>& row);

/// A CSV of `duration_s,left_mps,right_mps` rows (a header line and # comments allowed). `flag` names
/// the option in errors. Throws Error naming the file and line.
std::vector<WheelCommand> readWheelCommands(const std::string& path, const char* flag);

}  // namespace stereonav::app
