#pragma once
// A simulated mission's reports (docs/formats.md): report.json, trajectory.csv, map.png, report.md,
// and frames/ (the left image, the disparity and the remembered local map with its arcs) written by
// an observer as the mission maps them.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stereonav/behavior/mission_observer.hpp"
#include "stereonav/mission/simulated_mission.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::mission {

/// Writes every `every`-th mapped frame (and the first), at most `max_frames` of them, as
/// NNN_left.png, NNN_disparity.png and NNN_local_map.png into DIR/frames.partial while the mission
/// runs; writeRunReport moves them into DIR/frames, in place of the frames (the files so named,
/// nothing else) an earlier run left there. A run killed before its report leaves the earlier run's
/// report and frames as they were.
class FrameWriter final : public behavior::MissionObserver {
 public:
  explicit FrameWriter(std::filesystem::path dir, int every = 12, int max_frames = 6, int num_disparities = 128);
  void onFrame(const behavior::FrameRecord& frame) override;
  /// The files written, relative to DIR, three per frame.
  const std::vector<std::string>& files() const { return files_; }

 private:
  std::filesystem::path dir_;
  int every_, max_frames_, num_disparities_, index_ = 0;
  std::vector<std::string> files_;
};

struct RunReport {
  const sim::World* world;  ///< nullptr on a real robot (no top view behind the map)
  std::string title;        ///< the world's name, or the robot's (e.g. serial:/dev/ttyUSB0)
  std::uint64_t seed;
  const behavior::MissionOptions& options;
  std::string config_path;  ///< the robot config file ("" = none)
  const MissionOutcome& outcome;  ///< run with keep_track
  std::vector<std::string> frame_files;  ///< FrameWriter::files()
};

std::string reportJson(const RunReport& report);
std::string trajectoryCsv(const MissionOutcome& outcome);
std::string reportMarkdown(const RunReport& report);
/// The world's top view (where there is a world), the robot's world grid over it, the true (where
/// known) and estimated tracks, the goal. With `clearance_m`, the world grid coloured by the free
/// clearance seen above each cell up to that height (the body's) instead of by its classes.
cv::Mat missionMap(const sim::World* world, const MissionOutcome& outcome, std::optional<double> clearance_m = std::nullopt);

/// Writes DIR/report.json, trajectory.csv, map.png and report.md, each atomically.
void writeRunReport(const std::filesystem::path& dir, const RunReport& report);

}  // namespace stereonav::mission
