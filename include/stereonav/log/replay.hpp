#pragma once
// A recorded run played back through the stack (docs/logs.md). LogPlayer reads a log whole (the
// stereo pairs kept PNG-compressed until they are asked for); ReplayRobotIO hands the stack the
// recorded sensor frames and stereo pairs in order and compares every command the stack gives with
// the recorded one. With the recording's options the replay makes the very same decisions; with
// other options it shows where they part.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/behavior/mission_control.hpp"
#include "stereonav/core/robot_io.hpp"
#include "stereonav/io/mcap.hpp"
#include "stereonav/log/robot_messages.hpp"

namespace stereonav::log {

struct TimedPose {
  double time_s;
  Pose3 pose;
};

class LogPlayer {
 public:
  /// Throws Error naming the file when it is not a stereonav log or is truncated or corrupted.
  explicit LogPlayer(const std::filesystem::path& path);

  const io::mcap::Summary& summary() const { return summary_; }
  /// A metadata record's values (empty when the log has none of that name).
  const io::mcap::KeyValues& metadata(const std::string& name) const;

  struct Step {
    SensorRecord sensors;
    std::vector<std::uint8_t> left_png, right_png;  ///< with sensors.frame.stereo
  };
  const std::vector<Step>& steps() const { return steps_; }
  const std::vector<std::pair<double, MotorCommand>>& commands() const { return commands_; }
  const std::vector<TimedPose>& estimates() const { return estimates_; }  ///< per cycle
  const std::vector<TimedPose>& truth() const { return truth_; }          ///< per cycle; empty off the simulator
  const std::vector<std::pair<double, Eigen::Vector2d>>& goals() const { return goals_; }
  /// The true pose at `time_s` (the latest at or before it).
  std::optional<Pose3> truthAt(double time_s) const;

 private:
  io::mcap::Summary summary_;
  std::vector<Step> steps_;
  std::vector<std::pair<double, MotorCommand>> commands_;
  std::vector<TimedPose> estimates_, truth_;
  std::vector<std::pair<double, Eigen::Vector2d>> goals_;
};

/// What a replay found: how many commands matched the recording, and where they first parted.
struct ReplayComparison {
  long long commands = 0, commands_differing = 0;
  std::optional<double> first_difference_s;  ///< the robot time of the first command that differs
  std::string first_difference;              ///< what differed, in words
  long long requests_differing = 0;          ///< cycles that asked for a stereo pair the recording has not (or not)
  bool ran_past_end = false;                 ///< the stack wanted more than the log holds (it was stopped)
};

class ReplayRobotIO final : public RobotIO {
 public:
  /// Goals the recording received after its start are sent through `control` at the cycle they came
  /// in; at the log's end `control` stops the mission. `skip_first_goal`: the first recorded goal is
  /// the one the mission was made with.
  ReplayRobotIO(const LogPlayer& log, behavior::MissionControl& control, bool skip_first_goal);
  void command(const MotorCommand& command) override;
  SensorFrame advance(double dt_s, bool want_stereo) override;
  const ReplayComparison& comparison() const { return comparison_; }
  double time() const { return time_s_; }

 private:
  const LogPlayer& log_;
  behavior::MissionControl& control_;
  std::size_t step_ = 0, command_ = 0, goal_ = 0;
  double time_s_ = 0;
  SensorFrame last_;
  ReplayComparison comparison_;
};

}  // namespace stereonav::log
