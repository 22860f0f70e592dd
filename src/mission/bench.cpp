#include "stereonav/mission/bench.hpp"
#include "stereonav/mission/setup.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/sim/world.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::mission {

std::vector<std::string> expandWorlds(const std::string& spec) {
  std::vector<std::string> names;
  if (spec.starts_with("random:") && spec.find("..") != std::string::npos) {
    const std::string rest = spec.substr(7);
    const std::size_t dots = rest.find(".."), colon = rest.find(':', dots);
    long a = 0, b = 0;
    try {
      std::size_t used = 0;
      a = std::stol(rest.substr(0, dots), &used);
      if (used != dots) throw std::invalid_argument("a");
      const std::string bs = rest.substr(dots + 2, colon == std::string::npos ? std::string::npos : colon - dots - 2);
      b = std::stol(bs, &used);
      if (used != bs.size()) throw std::invalid_argument("b");
    } catch (const std::exception&) {
      throw Error(fmt::format("--worlds '{}': write {}, e.g. random:1..50", spec, sim::kRandomWorldsSyntax));
    }
    if (a < 0 || b < a || b - a >= 10000) throw Error(fmt::format("--worlds '{}': need 0 <= FIRST <= LAST, at most 10000 worlds", spec));
    const std::string difficulty = colon == std::string::npos ? "" : rest.substr(colon);
    for (long s = a; s <= b; ++s) names.push_back(fmt::format("random:{}{}", s, difficulty));
    return names;
  }
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string name = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!name.empty()) names.push_back(name);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (names.empty()) throw Error(fmt::format("--worlds '{}': no world named", spec));
  return names;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

BenchShard parseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const auto number = [](const std::string& digits) {
    if (digits.empty() || digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(digits);
  };
  const int k = slash == std::string::npos ? -1 : number(text.substr(0, slash));
  const int n = slash == std::string::npos ? -1 : number(text.substr(slash + 1));
  if (k < 1 || n < k || n > 10000) {
    throw Error(fmt::format("--shard '{}': write K/N with 1 <= K <= N <= 10000, e.g. --shard 3/8 "
                            "(Slurm: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT with --array=1-8)",
                            text));
  }
  return BenchShard{.index = k, .count = n};
}

std::vector<std::size_t> shardMissions(std::size_t total, const BenchShard& shard) {
  std::vector<std::size_t> missions;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < total; i += static_cast<std::size_t>(shard.count))
    missions.push_back(i);
  return missions;
}

std::vector<BenchMission> benchMissions(const std::string& worlds_spec, const BenchShard& shard,
                                        const robot::FaultSpec& faults) {
  const std::vector<std::string> names = expandWorlds(worlds_spec);
  std::vector<BenchMission> missions;
  for (const std::size_t i : shardMissions(names.size(), shard))
    missions.push_back(BenchMission{.name = names[i], .world = sim::loadWorld(names[i]), .seed = i + 1, .faults = faults});
  return missions;
}

BenchRow BenchRow::of(std::string world, std::uint64_t seed, const MissionOutcome& m) {
  return BenchRow{.world = std::move(world),
                  .seed = seed,
                  .status = m.result.status,
                  .success = m.success(),
                  .collision = m.collision.has_value(),
                  .goal_error_m = m.goal_error_m,
                  .est_error_m = m.est_error_m,
                  .path_length_m = m.path_length_m,
                  .shortest_m = m.shortest_m,
                  .spl = m.spl(),
                  .time_s = m.result.time_s,
                  .cycles = m.result.cycles,
                  .frames = m.result.frames,
                  .recoveries = m.result.recoveries,
                  .mean_cycle_ms = m.result.mean_cycle_ms,
                  .worst_cycle_ms = m.result.worst_cycle_ms,
                  .wall_s = m.wall_s,
                  .person_collision = m.collision && m.collision->kind == "person",
                  .person_stops_standing = m.people.stops_robot_standing,
                  .person_stops_moving = m.people.stops_robot_moving};
}

BenchSetup BenchSetup::of(std::string worlds_spec, const behavior::MissionOptions& options, std::string config_path,
                          const BenchShard& shard, const robot::FaultSpec& faults) {
  return BenchSetup{.worlds_spec = std::move(worlds_spec),
                    .estimator = std::string(positioning::toString(options.estimator)),
                    .matcher = std::string(stereo::toString(options.perception.matcher.kind)),
                    .config_path = std::move(config_path),
                    .faults = robot::describeFaults(faults),
                    .shard = shard,
                    .planner = std::string(plannerName(options))};
}

std::vector<BenchRow> runBench(const std::vector<BenchMission>& missions, const behavior::MissionOptions& options,
                               int jobs, const BenchProgress& progress) {
  std::vector<BenchRow> rows(missions.size());
  std::size_t done = 0;
  std::mutex lock_progress;
  const std::vector<std::string> errors = runInParallel(missions.size(), jobs, [&](std::size_t i) {
    const BenchMission& mission = missions[i];
    std::string error;
    rows[i].world = mission.name;
    rows[i].seed = mission.seed;
    try {
      const MissionOutcome outcome = simulateMission(
          mission.world, mission.world.goal, options,
          SimulatedMissionOptions{.seed = mission.seed, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {}, .wrap_io = {}, .faults = mission.faults});
      rows[i] = BenchRow::of(mission.name, mission.seed, outcome);
    } catch (const std::exception& e) {
      error = e.what();
    }
    const std::lock_guard<std::mutex> lock(lock_progress);
    ++done;
    if (progress) progress(done, missions.size(), rows[i], error);
    if (!error.empty()) throw Error(error);  // reported below, after every mission has run
  });
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty()) throw Error(fmt::format("mission in {} failed: {}", missions[i].name, errors[i]));
  return rows;
}

BenchSummary summarizeBench(const std::vector<BenchRow>& rows) {
  BenchSummary s;
  s.missions = rows.size();
  double spl = 0, cycle_ms = 0;
  std::vector<double> goal_errors;
  for (const BenchRow& row : rows) {
    s.successes += row.success;
    s.collisions += row.collision;
    s.person_collisions += row.person_collision;
    s.person_stops_standing += row.person_stops_standing;
    s.person_stops_moving += row.person_stops_moving;
    s.timeouts += row.status == behavior::MissionStatus::kTimeout;
    s.unreachable += row.status == behavior::MissionStatus::kUnreachable;
    spl += row.spl;
    cycle_ms += row.mean_cycle_ms;
    s.worst_cycle_ms = std::max(s.worst_cycle_ms, row.worst_cycle_ms);
    goal_errors.push_back(row.goal_error_m);
  }
  const double n = static_cast<double>(rows.size());
  s.success_rate = s.successes / n;
  s.success_ci95 = wilsonInterval(s.successes, static_cast<long>(rows.size()));
  s.median_goal_error_m = percentile(goal_errors, 0.5);
  s.p95_goal_error_m = percentile(goal_errors, 0.95);
  s.spl = spl / n;
  s.mean_cycle_ms = cycle_ms / n;
  return s;
}

}  // namespace stereonav::mission
