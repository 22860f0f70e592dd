#pragma once
// Every run as an MCAP log (docs/logs.md): a Recorder wraps the mission's RobotIO, so that every
// sensor frame, stereo pair and motor command that crossed the seam is logged as it crossed, and
// observes the mission, so that its poses, cycles, plans and world-grid snapshots are logged beside
// them. Foxglove's schemas where one fits (the images, poses, transforms, the grid), stereonav's own
// JSON schemas for the rest. A log replays bit for bit (log/replay.hpp).
#include <filesystem>
#include <memory>
#include <optional>

#include "stereonav/behavior/mission.hpp"
#include "stereonav/behavior/mission_observer.hpp"
#include "stereonav/core/robot_io.hpp"
#include "stereonav/io/mcap.hpp"

namespace stereonav::log {

/// The metadata record that says what recorded a log: the command's inputs (keys of docs/logs.md).
inline constexpr const char* kRunMetadata = "stereonav.run";
/// Written at the end: the recording's outcome (the truth where there is one).
inline constexpr const char* kOutcomeMetadata = "stereonav.outcome";

struct RecorderOptions {
  io::mcap::Compression compression = io::mcap::Compression::kZstd;
  double grid_period_s = 2.0;  ///< a world-grid snapshot at most this often (and one at the end)
};

class Recorder final : public behavior::MissionObserver {
 public:
  /// Creates PATH.tmp (renamed to PATH by close()); `run_info` becomes the kRunMetadata record.
  Recorder(const std::filesystem::path& path, const io::mcap::KeyValues& run_info, RecorderOptions options = {});
  ~Recorder() override;
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// The RobotIO to hand the mission: it passes every call to `inner` and logs it.
  std::unique_ptr<RobotIO> wrap(RobotIO& inner);
  /// The simulator's true pose (the report's truth on replay), after every cycle.
  void truth(double time_s, const Pose3& pose);

  void onGoal(const behavior::GoalRecord& goal) override;
  void onCycle(const behavior::CycleRecord& cycle) override;
  void onFrame(const behavior::FrameRecord& frame) override;
  void onPlan(const behavior::PlanRecord& plan) override;
  void onEnd(const behavior::MissionResult& result, const mapping::WorldGrid& grid) override;

  /// Writes `outcome` as the kOutcomeMetadata record, the summary, and moves the file into place.
  void close(const io::mcap::KeyValues& outcome = {});
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t messages() const { return writer_.messageCount(); }

 private:
  friend class RecordingRobotIO;
  void logCommand(double time_s, const MotorCommand& command);
  void logSensors(const SensorFrame& frame, double dt_s, bool want_stereo);

  std::filesystem::path path_;
  RecorderOptions options_;
  io::mcap::Writer writer_;
  std::uint16_t sensors_ = 0, command_ = 0, left_ = 0, right_ = 0, pose_ = 0, tf_ = 0, truth_ = 0, cycle_ = 0,
                plan_ = 0, grid_ = 0, goal_ = 0;
  double clock_s_ = 0, last_grid_s_ = -1e9;
};

}  // namespace stereonav::log
