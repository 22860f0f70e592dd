#pragma once
// Many missions in many worlds, one per thread at a time, and their statistics (bench-nav).
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "stereonav/core/statistics.hpp"
#include "stereonav/mission/simulated_mission.hpp"

namespace stereonav::mission {

/// "random:A..B[:difficulty]" -> random:A ... random:B; or world names separated by commas.
/// Throws Error naming the spec.
std::vector<std::string> expandWorlds(const std::string& spec);

struct BenchRow {
  std::string world;
  std::uint64_t seed = 0;
  MissionOutcome outcome;
};

struct BenchSummary {
  std::size_t missions = 0;
  int successes = 0, collisions = 0, timeouts = 0, unreachable = 0;
  double success_rate = 0;
  Interval success_ci95;  ///< Wilson: the missions are independent
  double median_goal_error_m = 0, p95_goal_error_m = 0;
  double spl = 0, mean_cycle_ms = 0, worst_cycle_ms = 0;
};

/// Progress, called under a lock as each mission ends: how many are done, the row, and the
/// mission's error ("" = none).
using BenchProgress = std::function<void(std::size_t done, std::size_t total, const BenchRow& row, const std::string& error)>;

/// Runs mission i in worlds[i] (named names[i]) with seed i + 1, from its start to its goal, on
/// `jobs` threads. Every mission runs; then the first failure, if any, is thrown as Error.
std::vector<BenchRow> runBench(const std::vector<std::string>& names, const std::vector<sim::World>& worlds,
                               const behavior::MissionOptions& options, int jobs, const BenchProgress& progress = {});

BenchSummary summarizeBench(const std::vector<BenchRow>& rows);

/// `p` in [0, 1], linear between ranks; NaN for none.
double percentile(std::vector<double> values, double p);

/// Writes DIR/results.csv (one row per mission) and DIR/summary.json, each atomically.
void writeBenchReport(const std::filesystem::path& dir, const std::vector<BenchRow>& rows, const BenchSummary& summary,
                      const std::string& worlds_spec, const behavior::MissionOptions& options,
                      const std::string& config_path);

}  // namespace stereonav::mission
