#pragma once
// A robot's mission options: the stack's defaults for the simulator's nominal robot, overlaid by the
// robot config file (docs/formats.md) and the command's positioning choices.
#include <string>
#include <string_view>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/config/robot_config.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::mission {

/// The missions' positioning unless the config or the caller says otherwise: complex positioning
/// with the camera's heading changes (docs/results.md: bench-nav, the most missions reached).
inline constexpr const char* kMissionEstimator = "complex_vo";
inline constexpr const char* kEstimatorHelp =
    "positioning: dead_reckoning, compass, complex (§II.C), ekf, complex_vo or ekf_vo (complex, the EKF, with the camera's heading changes)";

inline constexpr const char* kMatcherHelp =
    "stereo matcher: sad (block matching, eq. 9) or sgm (semi-global matching, dense on weak texture); the robot "
    "config's matcher key overrides";

inline constexpr const char* kPlannerHelp =
    "arc choice: global (the arc whose end has the lowest cost-to-go over the world grid, docs/planning.md) or "
    "paper (the arc whose end is nearest the goal in a straight line, §IV.B)";

/// The stack's options for the simulator's nominal robot.
behavior::MissionOptions defaultMissionOptions();

/// The nominal encoder geometry of a robot (what its odometry believes before calibration).
positioning::OdometryGeometry nominalOdometry(const sim::RobotGeometry& robot);

/// `flags` overlaid by the robot config file at `path` (empty: `flags` as they are), validated.
/// Throws Error naming the file, line and key, or the option, that is wrong.
config::RobotConfig robotConfig(const std::string& path, const config::RobotConfig& flags);

/// The positioning part of `options` from the robot config at `config_path` (empty: none), over
/// `estimator` (a name, see kEstimatorHelp) and the complex-positioning options; validated. Returns
/// the whole config applied (its other sections, e.g. the robot's devices, for the caller).
config::RobotConfig applyRobotConfig(behavior::MissionOptions& options, const std::string& config_path, const std::string& estimator,
                      const positioning::ComplexOptions& complex);

/// The same with a config's text (a log's record of it) instead of a file; `source` names it in errors.
config::RobotConfig applyRobotConfigText(behavior::MissionOptions& options, std::string_view yaml, const std::string& source,
                          const std::string& estimator, const positioning::ComplexOptions& complex);

/// An estimator's name -> kind; throws Error naming the choices.
positioning::EstimatorKind parseEstimatorKind(const std::string& name);
/// The --matcher name (sad or sgm); Error naming the flag otherwise.
stereo::MatcherKind parseMatcherKind(const std::string& name);
/// The --planner name (global or paper) into `options`; Error naming the flag otherwise.
void applyPlannerName(behavior::MissionOptions& options, const std::string& name);
/// The name of the planner `options` use (the --planner that gives them).
std::string_view plannerName(const behavior::MissionOptions& options);

}  // namespace stereonav::mission
