#pragma once
// stereonav's own messages in the logs (JSON, with JSON schemas): what RobotIO carried each cycle
// (the sensor frame, the motor command) and what the mission decided (the cycle, the plan). Doubles
// are written in their shortest exact form, so a log replays bit for bit.
#include <string>
#include <string_view>

#include "stereonav/behavior/mission_observer.hpp"
#include "stereonav/core/robot_io.hpp"

namespace stereonav::log {

/// One call of RobotIO::advance: what the stack asked for and what came back. The stereo pair's
/// images travel on their own channels; here only its time and geometry.
struct SensorRecord {
  double dt_s = 0;
  bool want_stereo = false;
  SensorFrame frame;  ///< frame.stereo, when present, without its images
};

extern const char* const kSensorFrameSchema;   ///< stereonav.SensorFrame
extern const char* const kMotorCommandSchema;  ///< stereonav.MotorCommand
extern const char* const kCycleSchema;         ///< stereonav.Cycle
extern const char* const kPlanSchema;          ///< stereonav.Plan
extern const char* const kGoalSchema;          ///< stereonav.Goal

std::string sensorFrameJson(const SensorFrame& frame, double dt_s, bool want_stereo);
/// Throws Error naming `where` when a field is missing or not a number.
SensorRecord parseSensorFrame(std::string_view json, const std::string& where);

std::string motorCommandJson(double time_s, const MotorCommand& command);
/// The command and the robot time it was given at.
std::pair<double, MotorCommand> parseMotorCommand(std::string_view json, const std::string& where);

std::string goalJson(const behavior::GoalRecord& goal);
std::pair<double, Eigen::Vector2d> parseGoal(std::string_view json, const std::string& where);

std::string cycleJson(const behavior::CycleRecord& cycle);
/// The cycle's time and estimated pose (what a replay compares).
std::pair<double, Pose3> parseCycle(std::string_view json, const std::string& where);

std::string planJson(const behavior::PlanRecord& plan);

}  // namespace stereonav::log
