// stereonav bench-nav: many missions (one per thread at a time) and their statistics.
#include <algorithm>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include "commands.hpp"
#include "parallel.hpp"
#include "map_setup.hpp"
#include "mission_runner.hpp"
#include "robot_setup.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/statistics.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"

namespace stereonav::app {
namespace {

struct BenchArgs {
  std::string worlds = "random:1..20", out = "stereonav-bench-nav";
  int jobs = 0;
  std::string estimator = kMissionEstimator, config;
};

/// "random:A..B[:difficulty]" -> random:A ... random:B; or a comma-separated list of world names.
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

struct Row {
  std::string world;
  MissionOutcome m;
};

void runBenchNav(const BenchArgs& a) {
  const std::vector<std::string> names = expandWorlds(a.worlds);
  std::vector<sim::World> worlds;
  for (const auto& n : names) worlds.push_back(sim::loadWorld(n));  // every world readable before any mission
  const int jobs = resolveJobs(a.jobs);
  behavior::MissionOptions options = defaultMissionOptions();
  applyRobotConfig(options, a.config, a.estimator, options.complex);
  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  fmt::print("{} missions on {} thread{}\n", worlds.size(), jobs, jobs == 1 ? "" : "s");

  std::vector<Row> rows(worlds.size());
  std::size_t done = 0;
  std::mutex print;
  const std::vector<std::string> errors = runInParallel(worlds.size(), jobs, [&](std::size_t i) {
    std::string error;
    try {
      rows[i] = Row{names[i], simulateMission(worlds[i], worlds[i].goal, options, i + 1, false)};
    } catch (const std::exception& e) {
      error = e.what();
    }
    const std::lock_guard<std::mutex> lock(print);
    const MissionOutcome& m = rows[i].m;
    fmt::print("[{:>3}/{}] {:<22} {:<12} goal error {:.3f} m  {:.1f} s sim / {:.1f} s wall\n", ++done, worlds.size(), names[i],
               error.empty() ? std::string(behavior::toString(m.result.status)) : "error: " + error, m.goal_error_m,
               m.result.time_s, m.wall_s);
    if (!error.empty()) throw Error(error);  // reported below, after every mission has run
  });
  for (std::size_t i = 0; i < errors.size(); ++i)
    if (!errors[i].empty()) throw Error(fmt::format("mission in {} failed: {}", names[i], errors[i]));

  std::string csv =
      "world,seed,status,success,goal_error_m,est_error_m,collision,path_length_m,shortest_path_m,spl,time_s,cycles,frames,"
      "recoveries,mean_cycle_ms,worst_cycle_ms,wall_s\n";
  int successes = 0, collisions = 0, timeouts = 0, unreachable = 0;
  double spl = 0, cycle_ms = 0, worst_ms = 0;
  std::vector<double> goal_errors;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const MissionOutcome& m = rows[i].m;
    successes += m.success();
    collisions += m.collision.has_value();
    timeouts += m.result.status == behavior::MissionStatus::kTimeout;
    unreachable += m.result.status == behavior::MissionStatus::kUnreachable;
    spl += m.spl();
    cycle_ms += m.result.mean_cycle_ms;
    worst_ms = std::max(worst_ms, m.result.worst_cycle_ms);
    goal_errors.push_back(m.goal_error_m);
    csv += fmt::format("{},{},{},{},{:.4f},{:.4f},{},{:.3f},{},{:.4f},{:.2f},{},{},{},{:.4f},{:.4f},{:.3f}\n", rows[i].world, i + 1,
                       behavior::toString(m.result.status), m.success() ? 1 : 0, m.goal_error_m, m.est_error_m,
                       m.collision ? 1 : 0, m.path_length_m, m.shortest_m ? fmt::format("{:.3f}", *m.shortest_m) : "",
                       m.spl(), m.result.time_s, m.result.cycles, m.result.frames, m.result.recoveries, m.result.mean_cycle_ms,
                       m.result.worst_cycle_ms, m.wall_s);
  }
  const double n = static_cast<double>(rows.size());
  const double median = percentile(goal_errors, 0.5), p95 = percentile(goal_errors, 0.95);
  const Interval success_ci = wilsonInterval(successes, static_cast<long>(rows.size()));  // missions are independent
  io::writeFileAtomically(dir / "results.csv", csv);
  io::writeFileAtomically(
      dir / "summary.json",
      fmt::format("{{\n  \"worlds\": {},\n  \"estimator\": \"{}\",\n  \"config\": {},\n  \"missions\": {},\n  \"success_rate\": {:.4f},\n"
                  "  \"success_rate_ci95\": [{:.4f}, {:.4f}],\n  \"collisions\": {},\n"
                  "  \"timeouts\": {},\n  \"unreachable\": {},\n  \"median_goal_error_m\": {:.4f},\n  \"p95_goal_error_m\": {:.4f},\n"
                  "  \"spl\": {:.4f},\n  \"mean_cycle_ms\": {:.4f},\n  \"worst_cycle_ms\": {:.4f}\n}}\n",
                  io::jsonString(a.worlds), positioning::toString(options.estimator),
                  io::jsonStringOrNull(a.config), rows.size(), successes / n,
                  success_ci.lo, success_ci.hi, collisions, timeouts, unreachable, median, p95, spl / n, cycle_ms / n,
                  worst_ms));
  fmt::print("\n{:<26} {}\n{:<26} {:.1f} % (95 % interval {:.1f}-{:.1f} %, Wilson)\n{:<26} {}\n{:<26} {}\n{:<26} {}\n{:<26} {:.3f} m / {:.3f} m\n{:<26} {:.3f}\n"
             "{:<26} {:.2f} ms / {:.2f} ms\n",
             "missions", rows.size(), "success rate", 100.0 * successes / n, 100.0 * success_ci.lo,
             100.0 * success_ci.hi, "collisions", collisions, "timeouts", timeouts,
             "unreachable", unreachable, "goal error median / p95", median, p95, "SPL", spl / n, "cycle mean / worst",
             cycle_ms / n, worst_ms);
  fmt::print("wrote {}/{{results.csv,summary.json}}\n", a.out);
}

}  // namespace

void registerBenchNav(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench-nav", "many missions in random worlds: success, collisions, goal error, SPL (§V)");
  cmd->add_option("--worlds", a->worlds, "random:FIRST..LAST[:easy|default|hard], or worlds separated by commas")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions at a time (0 = one per core)")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, kEstimatorHelp)
      ->capture_default_str();
  addRobotConfigFlag(*cmd, a->config);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->callback([a] { runBenchNav(*a); });
}

}  // namespace stereonav::app
