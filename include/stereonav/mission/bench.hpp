#pragma once
// Many missions in many worlds, one per thread at a time, and their statistics (bench-nav); split
// into shards for a batch scheduler and merged back exactly (docs/cluster.md).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/core/statistics.hpp"
#include "stereonav/mission/simulated_mission.hpp"

namespace stereonav::mission {

/// "random:A..B[:difficulty]" -> random:A ... random:B; or world names separated by commas.
/// Throws Error naming the spec.
std::vector<std::string> expandWorlds(const std::string& spec);

/// Shard `index` of `count` (1-based, as Slurm's array task ids usually are): missions i with
/// i mod count == index - 1, so that neighbouring seeds (and the easy and hard worlds among them)
/// spread over the shards.
struct BenchShard {
  int index = 1, count = 1;
  bool whole() const { return count == 1; }
};
/// "K/N" with 1 <= K <= N <= 10000; throws Error naming the flag's value and the fix.
BenchShard parseShard(const std::string& text);
/// The missions (0-based, ascending) of `shard` among `total`.
std::vector<std::size_t> shardMissions(std::size_t total, const BenchShard& shard);

/// A mission to run: its world's name, the world, and the seed (the mission's index in the whole
/// run + 1, whichever shard runs it).
struct BenchMission {
  std::string name;
  sim::World world;
  std::uint64_t seed = 0;
  robot::FaultSpec faults;  ///< injected between the simulator and the stack (docs/faults.md)
};
/// The shard's missions of `worlds_spec`, every world loaded before any mission runs, each with `faults`.
std::vector<BenchMission> benchMissions(const std::string& worlds_spec, const BenchShard& shard = {},
                                        const robot::FaultSpec& faults = {});

/// One mission's results: what results.csv holds, read back without loss.
struct BenchRow {
  std::string world;
  std::uint64_t seed = 0;
  behavior::MissionStatus status = behavior::MissionStatus::kRunning;
  bool success = false, collision = false;
  double goal_error_m = 0, est_error_m = 0, path_length_m = 0;
  std::optional<double> shortest_m;
  double spl = 0, time_s = 0;
  int cycles = 0, frames = 0, recoveries = 0;
  double mean_cycle_ms = 0, worst_cycle_ms = 0, wall_s = 0;
  bool person_collision = false;  ///< the collision was the robot driving into a person
  int person_stops_standing = 0, person_stops_moving = 0;  ///< sim::PeopleEvents

  static BenchRow of(std::string world, std::uint64_t seed, const MissionOutcome& outcome);
  bool operator==(const BenchRow&) const = default;
};

struct BenchSummary {
  std::size_t missions = 0;
  int successes = 0, collisions = 0, timeouts = 0, unreachable = 0;
  int person_collisions = 0;  ///< of the collisions, the robot into a person
  int person_stops_standing = 0, person_stops_moving = 0;  ///< people who stopped at the robot
  double success_rate = 0;
  Interval success_ci95;  ///< Wilson: the missions are independent
  double median_goal_error_m = 0, p95_goal_error_m = 0;
  double spl = 0, mean_cycle_ms = 0, worst_cycle_ms = 0;
};

/// What a run was (summary.json's header): a merge takes only shards of one and the same run.
struct BenchSetup {
  std::string worlds_spec, estimator, matcher, config_path;  ///< config_path "" = none
  std::string faults;  ///< robot::describeFaults; "" = none
  BenchShard shard;
  std::string planner = "global";  ///< mission::plannerName
  static BenchSetup of(std::string worlds_spec, const behavior::MissionOptions& options, std::string config_path,
                       const BenchShard& shard = {}, const robot::FaultSpec& faults = {});
};

/// Progress, called under a lock as each mission ends: how many are done, the row, and the
/// mission's error ("" = none).
using BenchProgress = std::function<void(std::size_t done, std::size_t total, const BenchRow& row, const std::string& error)>;

/// Runs every mission from its world's start to its goal with its seed, on `jobs` threads; the rows
/// in the missions' order. Every mission runs; then the first failure, if any, is thrown as Error.
std::vector<BenchRow> runBench(const std::vector<BenchMission>& missions, const behavior::MissionOptions& options,
                               int jobs, const BenchProgress& progress = {});

/// The statistics of `rows`, taken in their order (the merge sorts by seed first, so that its sums
/// are the whole run's to the last bit).
BenchSummary summarizeBench(const std::vector<BenchRow>& rows);

/// `p` in [0, 1], linear between ranks; NaN for none.
double percentile(std::vector<double> values, double p);

/// Writes DIR/results.csv (one row per mission, numbers in full precision) and DIR/summary.json,
/// each atomically.
void writeBenchReport(const std::filesystem::path& dir, const std::vector<BenchRow>& rows, const BenchSummary& summary,
                      const BenchSetup& setup);

/// Reads DIR/results.csv as writeBenchReport wrote it; throws Error naming the file and line.
std::vector<BenchRow> readBenchResults(const std::filesystem::path& dir);
/// Reads DIR/summary.json's header; throws Error naming the file.
BenchSetup readBenchSetup(const std::filesystem::path& dir);

/// Combines the reports of every shard of one run (each DIR as bench-nav --shard K/N wrote it) into
/// the rows and setup of the whole run, as one unsharded run would have written them. Throws Error
/// naming the directory for a shard missing, given twice, of another run, or whose rows are not the
/// shard's missions.
struct MergedBench {
  BenchSetup setup;
  std::vector<BenchRow> rows;
};
MergedBench mergeBenchShards(const std::vector<std::filesystem::path>& dirs);

}  // namespace stereonav::mission
