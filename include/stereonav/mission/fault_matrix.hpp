#pragma once
// The fault matrix (fault-matrix, docs/faults.md): every fault kind at two severities against the
// same worlds, each mission measured against the truth: success, collisions, NaN poses, crashes,
// the positioning error at the stop, and how the stack reported the fault.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "stereonav/mission/bench.hpp"
#include "stereonav/robot/faults.hpp"

namespace stereonav::mission {

/// One column of the matrix: a fault kind at a severity ("none" for the baseline without faults).
struct FaultCase {
  std::string fault, severity;
  robot::FaultSpec spec;
};

/// The baseline, then every kind at "low" and "high" (the table in docs/faults.md).
std::vector<FaultCase> faultMatrixCases();
/// `cases` whose fault is named in `kinds` (comma-separated; "" = all) and whose severity is
/// `severity` ("low", "high" or "both"); the baseline always. Throws Error naming a bad name.
std::vector<FaultCase> selectFaultCases(const std::vector<FaultCase>& cases, const std::string& kinds,
                                        const std::string& severity);

struct FaultMissionRow {
  std::string fault, severity;
  BenchRow row;
  bool poses_finite = true;  ///< every cycle's estimated pose
  std::string error;         ///< the mission threw (a crash the stack caught no other way); "" = none
  long long injected = 0;    ///< readings, cycles or commands the fault layer changed
  std::string reason;        ///< the mission's own stop reason
  long long compass_rejected = 0, visual_rejected = 0;
};

struct FaultCell {
  std::string fault, severity, spec;
  int missions = 0, successes = 0, collisions = 0, nan_poses = 0, crashes = 0;
  double success_rate = 0, median_est_error_m = 0, median_goal_error_m = 0, mean_injected = 0;
  std::string statuses;  ///< how the missions ended, e.g. "reached 18, timeout 2"
};

using FaultMatrixProgress = std::function<void(std::size_t done, std::size_t total, const FaultMissionRow& row)>;

/// Every mission of `worlds` under every case, on `jobs` threads; rows case by case, world by world.
/// A mission that throws is a row with its error, not an exception.
std::vector<FaultMissionRow> runFaultMatrix(const std::vector<BenchMission>& worlds, const std::vector<FaultCase>& cases,
                                            const behavior::MissionOptions& options, int jobs,
                                            const FaultMatrixProgress& progress = {});

std::vector<FaultCell> summarizeFaultMatrix(const std::vector<FaultMissionRow>& rows, const std::vector<FaultCase>& cases);

/// Writes DIR/missions.csv (a row per mission), matrix.csv and matrix.json (a row per case) and
/// matrix.png (success by fault and severity), each atomically.
void writeFaultMatrix(const std::filesystem::path& dir, const std::vector<FaultMissionRow>& rows,
                      const std::vector<FaultCell>& cells, const std::string& worlds_spec);

}  // namespace stereonav::mission
