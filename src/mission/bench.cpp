#include "stereonav/mission/bench.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"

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
      throw Error(fmt::format("--worlds '{}': write random:FIRST..LAST[:easy|default|hard], e.g. random:1..50", spec));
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

std::vector<BenchRow> runBench(const std::vector<std::string>& names, const std::vector<sim::World>& worlds,
                               const behavior::MissionOptions& options, int jobs, const BenchProgress& progress) {
  std::vector<BenchRow> rows(worlds.size());
  std::size_t done = 0;
  std::mutex lock_progress;
  const std::vector<std::string> errors = runInParallel(worlds.size(), jobs, [&](std::size_t i) {
    std::string error;
    rows[i].world = names[i];
    rows[i].seed = i + 1;
    try {
      rows[i].outcome = simulateMission(worlds[i], worlds[i].goal, options, SimulatedMissionOptions{.seed = i + 1, .keep_track = false, .observers = {}, .control = nullptr, .on_truth = {}, .wrap_io = {}});
    } catch (const std::exception& e) {
      error = e.what();
    }
    const std::lock_guard<std::mutex> lock(lock_progress);
    ++done;
    if (progress) progress(done, worlds.size(), rows[i], error);
    if (!error.empty()) throw Error(error);  // reported below, after every mission has run
  });
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty()) throw Error(fmt::format("mission in {} failed: {}", names[i], errors[i]));
  return rows;
}

BenchSummary summarizeBench(const std::vector<BenchRow>& rows) {
  BenchSummary s;
  s.missions = rows.size();
  double spl = 0, cycle_ms = 0;
  std::vector<double> goal_errors;
  for (const BenchRow& row : rows) {
    const MissionOutcome& m = row.outcome;
    s.successes += m.success();
    s.collisions += m.collision.has_value();
    s.timeouts += m.result.status == behavior::MissionStatus::kTimeout;
    s.unreachable += m.result.status == behavior::MissionStatus::kUnreachable;
    spl += m.spl();
    cycle_ms += m.result.mean_cycle_ms;
    s.worst_cycle_ms = std::max(s.worst_cycle_ms, m.result.worst_cycle_ms);
    goal_errors.push_back(m.goal_error_m);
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

void writeBenchReport(const std::filesystem::path& dir, const std::vector<BenchRow>& rows, const BenchSummary& s,
                      const std::string& worlds_spec, const behavior::MissionOptions& options,
                      const std::string& config_path) {
  std::string csv =
      "world,seed,status,success,goal_error_m,est_error_m,collision,path_length_m,shortest_path_m,spl,time_s,cycles,frames,"
      "recoveries,mean_cycle_ms,worst_cycle_ms,wall_s\n";
  for (const BenchRow& row : rows) {
    const MissionOutcome& m = row.outcome;
    csv += fmt::format("{},{},{},{},{:.4f},{:.4f},{},{:.3f},{},{:.4f},{:.2f},{},{},{},{:.4f},{:.4f},{:.3f}\n", row.world, row.seed,
                       behavior::toString(m.result.status), m.success() ? 1 : 0, m.goal_error_m, m.est_error_m,
                       m.collision ? 1 : 0, m.path_length_m, m.shortest_m ? fmt::format("{:.3f}", *m.shortest_m) : "",
                       m.spl(), m.result.time_s, m.result.cycles, m.result.frames, m.result.recoveries, m.result.mean_cycle_ms,
                       m.result.worst_cycle_ms, m.wall_s);
  }
  io::ensureDirectory(dir);
  io::writeFileAtomically(dir / "results.csv", csv);
  io::writeFileAtomically(
      dir / "summary.json",
      fmt::format("{{\n  \"worlds\": {},\n  \"estimator\": \"{}\",\n  \"config\": {},\n  \"missions\": {},\n  \"success_rate\": {:.4f},\n"
                  "  \"success_rate_ci95\": [{:.4f}, {:.4f}],\n  \"collisions\": {},\n"
                  "  \"timeouts\": {},\n  \"unreachable\": {},\n  \"median_goal_error_m\": {:.4f},\n  \"p95_goal_error_m\": {:.4f},\n"
                  "  \"spl\": {:.4f},\n  \"mean_cycle_ms\": {:.4f},\n  \"worst_cycle_ms\": {:.4f}\n}}\n",
                  io::jsonString(worlds_spec), positioning::toString(options.estimator),
                  io::jsonStringOrNull(config_path), s.missions, s.success_rate, s.success_ci95.lo, s.success_ci95.hi,
                  s.collisions, s.timeouts, s.unreachable, s.median_goal_error_m, s.p95_goal_error_m, s.spl,
                  s.mean_cycle_ms, s.worst_cycle_ms));
}

}  // namespace stereonav::mission
